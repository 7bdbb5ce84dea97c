// shader_compiler.cpp — glslang front end + GlslangToSpv with a file-system includer.
#include "renderer/gpu/shader_compiler.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <sstream>

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

namespace diffenv {

namespace fs = std::filesystem;

namespace {

bool readText(const fs::path& path, std::string& out) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();
  out = ss.str();
  return bool(f) || f.eof();
}

// "..." includes: next to the includer first, then each include folder. <...> only the folders.
class FileIncluder : public glslang::TShader::Includer {
 public:
  FileIncluder(std::string rootName, std::vector<std::string> dirs)
      : rootName_(std::move(rootName)), dirs_(std::move(dirs)) {}

  IncludeResult* includeLocal(const char* header, const char* includer, size_t) override {
    std::string from = (includer && *includer) ? includer : rootName_;
    fs::path dir = fs::path(from).parent_path();
    return tryOpen(dir / header);
  }

  IncludeResult* includeSystem(const char* header, const char*, size_t) override {
    for (const std::string& d : dirs_)
      if (IncludeResult* r = tryOpen(fs::path(d) / header)) return r;
    return nullptr;
  }

  void releaseInclude(IncludeResult* r) override {
    if (!r) return;
    delete static_cast<std::string*>(r->userData);
    delete r;
  }

 private:
  IncludeResult* tryOpen(const fs::path& p) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) return nullptr;
    auto text = std::make_unique<std::string>();
    if (!readText(p, *text)) return nullptr;
    std::string* owned = text.release();
    return new IncludeResult(p.lexically_normal().string(), owned->data(), owned->size(), owned);
  }

  std::string rootName_;
  std::vector<std::string> dirs_;
};

EShLanguage toGlslang(ShaderStage s) {
  switch (s) {
    case ShaderStage::Vertex: return EShLangVertex;
    case ShaderStage::Fragment: return EShLangFragment;
    default: return EShLangCompute;
  }
}

void initOnce() {
  static std::once_flag once;
  std::call_once(once, [] { glslang::InitializeProcess(); });
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

const EShMessages kMessages = EShMessages(EShMsgSpvRules | EShMsgVulkanRules);

// Parses `source` into `shader` and links it alone into `program` (which keeps a pointer to `shader`);
// "" on success, else the log naming the file.
std::string parseAndLink(glslang::TShader& shader, glslang::TProgram& program, const std::string& source,
                         const std::string& name, const std::vector<std::string>& includeDirs) {
  initOnce();
  const EShLanguage lang = shader.getStage();
  const char* text = source.c_str();
  const int length = int(source.size());
  const char* names = name.c_str();
  shader.setStringsWithLengthsAndNames(&text, &length, &names, 1);
  shader.setEnvInput(glslang::EShSourceGlsl, lang, glslang::EShClientVulkan, 100);
  shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_2);
  shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_5);
  FileIncluder includer(name, includeDirs);
  if (!shader.parse(GetDefaultResources(), 100, false, kMessages, includer)) {
    std::string log = trimmed(shader.getInfoLog());  // "ERROR: name:line: ..." lines name the file already
    return log.find(name) != std::string::npos ? log : name + ": " + log;
  }
  program.addShader(&shader);
  if (!program.link(kMessages)) return name + ": link: " + trimmed(program.getInfoLog());
  return {};
}

}  // namespace

Result<ShaderStage> stageOfPath(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (ext == ".vert") return Result<ShaderStage>::ok(ShaderStage::Vertex);
  if (ext == ".frag") return Result<ShaderStage>::ok(ShaderStage::Fragment);
  if (ext == ".comp") return Result<ShaderStage>::ok(ShaderStage::Compute);
  return Result<ShaderStage>::fail(path + ": not a shader stage (expected .vert, .frag or .comp)");
}

Result<std::vector<uint32_t>> compileGlsl(const std::string& source, ShaderStage stage, const std::string& name,
                                          const std::vector<std::string>& includeDirs) {
  using R = Result<std::vector<uint32_t>>;
  const EShLanguage lang = toGlslang(stage);
  glslang::TShader shader(lang);
  glslang::TProgram program;
  if (std::string error = parseAndLink(shader, program, source, name, includeDirs); !error.empty())
    return R::fail(error);
  std::vector<uint32_t> spirv;
  spv::SpvBuildLogger logger;
  glslang::SpvOptions options;
  glslang::GlslangToSpv(*program.getIntermediate(lang), spirv, &logger, &options);
  std::string spvLog = logger.getAllMessages();
  if (spirv.empty()) return R::fail(name + ": SPIR-V generation failed: " + trimmed(spvLog));
  return R::ok(std::move(spirv));
}

Result<std::vector<uint32_t>> compileShaderFile(const std::string& path, const std::vector<std::string>& includeDirs) {
  using R = Result<std::vector<uint32_t>>;
  Result<ShaderStage> stage = stageOfPath(path);
  if (!stage) return R::fail(stage.error());
  std::string source;
  if (!readText(path, source)) return R::fail(path + ": cannot read the file");
  return compileGlsl(source, *stage, path, includeDirs);
}

Result<std::vector<ReflectedBlock>> reflectShaderBlocks(const std::string& path,
                                                        const std::vector<std::string>& includeDirs) {
  using R = Result<std::vector<ReflectedBlock>>;
  Result<ShaderStage> stage = stageOfPath(path);
  if (!stage) return R::fail(stage.error());
  std::string source;
  if (!readText(path, source)) return R::fail(path + ": cannot read the file");
  glslang::TShader shader(toGlslang(*stage));
  glslang::TProgram program;
  if (std::string error = parseAndLink(shader, program, source, path, includeDirs); !error.empty())
    return R::fail(error);
  if (!program.buildReflection(EShReflectionAllBlockVariables)) return R::fail(path + ": reflection failed");
  std::vector<ReflectedBlock> blocks;
  for (int i = 0; i < program.getNumUniformBlocks(); ++i) {
    const glslang::TObjectReflection& b = program.getUniformBlock(i);
    blocks.push_back({b.name, b.size, {}});
  }
  for (int i = 0; i < program.getNumUniformVariables(); ++i) {
    const glslang::TObjectReflection& u = program.getUniform(i);
    if (u.index >= 0 && u.index < int(blocks.size())) blocks[u.index].members.push_back({u.name, u.offset});
  }
  return R::ok(std::move(blocks));
}

Result<ShaderSet> compileShaderSet(const std::string& shaderDir) {
  const std::vector<std::string> inc = {(fs::path(shaderDir) / "shared").string()};
  ShaderSet set;
  struct Item {
    const char* file;
    std::vector<uint32_t>* out;
  } items[] = {{"scene.vert", &set.sceneVert},
               {"shade.frag", &set.shadeFrag},
               {"background.vert", &set.backgroundVert},
               {"background.frag", &set.backgroundFrag}};
  for (const Item& it : items) {
    Result<std::vector<uint32_t>> r = compileShaderFile((fs::path(shaderDir) / it.file).string(), inc);
    if (!r) return Result<ShaderSet>::fail(r.error());
    *it.out = r.take();
  }
  return Result<ShaderSet>::ok(std::move(set));
}

std::string firstLines(const std::string& log, int maxLines) {
  std::string out;
  int lines = 0;
  std::istringstream ss(log);
  std::string line;
  while (std::getline(ss, line)) {
    if (lines == maxLines) {
      out += "\n...";
      break;
    }
    out += (lines ? "\n" : "") + line;
    ++lines;
  }
  return out;
}

}  // namespace diffenv
