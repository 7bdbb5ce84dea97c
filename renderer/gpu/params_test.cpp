// params_test.cpp — the parameter blocks of every shader, as glslang lays them out (std140 uniform buffers,
// std430 push constants), against the C++ layout of the same structs (shaders/shared/shading_params.h),
// member by member: the static_asserts there check the 16-byte rule, this checks the offsets themselves.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "renderer/gpu/shader_compiler.h"
#include "shading_params.h"

namespace diffenv {
namespace {

struct CppMember {
  const char* type;
  const char* name;
  size_t offset;
};
#define M(T, m) \
  { #T, #m, offsetof(gpu::T, m) }
// Every member of every block struct, grouped by struct: a member added to shading_params.h needs its entry
// here (the test fails naming it otherwise).
// clang-format off
const CppMember kMembers[] = {
    M(FrameParams, viewProj), M(FrameParams, invViewProj), M(FrameParams, cameraPos), M(FrameParams, env),
        M(FrameParams, roughness), M(FrameParams, sampling), M(FrameParams, flags), M(FrameParams, envRotation),
    M(PyramidParams, info), M(PyramidParams, rect), M(PyramidParams, level), M(PyramidParams, node),
    M(PrefilterParams, rect), M(PrefilterParams, kernel), M(PrefilterParams, source),
    M(MaterialParams, roughnessUv), M(MaterialParams, normalUv), M(MaterialParams, baseColorUv),
        M(MaterialParams, baseColor), M(MaterialParams, normal), M(MaterialParams, texCoord), M(MaterialParams, roughness),
    M(DrawParams, material), M(DrawParams, center), M(DrawParams, frame),
    M(PresentParams, display), M(PresentParams, mode),
};
// clang-format on
#undef M

// The GLSL blocks: each holds one struct of shading_params.h under an instance name.
struct CppBlock {
  const char* type;
  const char* instance;
  size_t size;
};
const std::map<std::string, CppBlock> kBlocks = {
    {"FrameBlock", {"FrameParams", "frame", sizeof(gpu::FrameParams)}},
    {"PyramidBlock", {"PyramidParams", "pyramid", sizeof(gpu::PyramidParams)}},
    {"PrefilterBlock", {"PrefilterParams", "level", sizeof(gpu::PrefilterParams)}},
    {"MaterialBlock", {"MaterialParams", "material", sizeof(gpu::MaterialParams)}},
    {"DrawBlock", {"DrawParams", "draw", sizeof(gpu::DrawParams)}},
    {"PresentBlock", {"PresentParams", "present", sizeof(gpu::PresentParams)}},
};

// Blocks that hold one runtime array of plain words (std430: a stride of 4, as the std::vector<uint32_t> the
// C++ side fills): the block and its array.
const std::map<std::string, std::string> kWordArrays = {
    {"RingNodes", "ringNodes"},  // prefilter.comp, from renderer/gpu/pyramid.cpp's writeRingNodes
};

const CppMember* findMember(const std::string& type, const std::string& name) {
  for (const CppMember& m : kMembers)
    if (type == m.type && name == m.name) return &m;
  return nullptr;
}

// What the blocks glslang reflected from `file` have that the C++ structs do not: one line per difference
// (an unknown block, a size, a member missing from the table, an offset). Adds what it matched to the sets.
std::vector<std::string> drift(const std::string& file, const std::vector<ReflectedBlock>& blocks,
                               std::set<std::string>& blocksSeen, std::set<std::string>& membersSeen) {
  std::vector<std::string> out;
  for (const ReflectedBlock& b : blocks) {
    if (auto a = kWordArrays.find(b.name); a != kWordArrays.end()) {
      if (b.members.size() != 1 || b.members[0].name.rfind(a->second, 0) != 0 || b.members[0].offset != 0)
        out.push_back(file + ": " + b.name + " is no longer one array " + a->second + " of words");
      blocksSeen.insert(b.name);
      continue;
    }
    auto it = kBlocks.find(b.name);
    if (it == kBlocks.end()) {
      out.push_back(file + ": block " + b.name + " is not a struct of shading_params.h (or not in this test's table)");
      continue;
    }
    const CppBlock& cpp = it->second;
    blocksSeen.insert(b.name);
    if (size_t(b.size) != cpp.size)
      out.push_back(file + ": " + b.name + " is " + std::to_string(b.size) + " bytes, " + cpp.type + " " +
                    std::to_string(cpp.size));
    const std::string prefix = std::string(cpp.instance) + ".";
    for (const ReflectedBlock::Member& m : b.members) {
      if (m.name.rfind(prefix, 0) != 0) {
        out.push_back(file + ": " + b.name + " member " + m.name + " is not under " + prefix);
        continue;
      }
      std::string name = m.name.substr(prefix.size());
      name = name.substr(0, name.find('['));  // rect[0]: the array itself
      const CppMember* c = findMember(cpp.type, name);
      if (!c) {
        out.push_back(file + ": " + cpp.type + "." + name + " is not in this test's table");
        continue;
      }
      if (size_t(m.offset) != c->offset)
        out.push_back(file + ": " + cpp.type + "." + name + " at offset " + std::to_string(m.offset) + ", C++ " +
                      std::to_string(c->offset));
      membersSeen.insert(std::string(cpp.type) + "." + name);
    }
  }
  return out;
}

// Every stage in shaders/ (a new shader is checked without a line here).
std::vector<std::string> shaderFiles() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(DIFFENV_SHADER_DIR)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".vert" || ext == ".frag" || ext == ".comp") files.push_back(e.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

TEST(ShadingParams, GlslangOffsetsMatchTheCppStructs) {
  const std::string dir = DIFFENV_SHADER_DIR;
  const std::vector<std::string> files = shaderFiles();
  for (const char* known : {"scene.vert", "shade.frag", "background.vert", "background.frag", "prefilter.comp",
                            "present.vert", "present.frag"})
    EXPECT_NE(std::find(files.begin(), files.end(), known), files.end()) << known << " not found in " << dir;
  std::set<std::string> blocksSeen, membersSeen;
  for (const std::string& file : files) {
    Result<std::vector<ReflectedBlock>> r = reflectShaderBlocks(dir + "/" + file, {dir + "/shared"});
    ASSERT_TRUE(r) << r.error();
    for (const std::string& d : drift(file, *r, blocksSeen, membersSeen)) ADD_FAILURE() << d;
  }
  EXPECT_EQ(blocksSeen.size(), kBlocks.size() + kWordArrays.size())
      << "a block of this table is in none of the shaders";
  for (const CppMember& m : kMembers)
    EXPECT_TRUE(membersSeen.count(std::string(m.type) + "." + m.name)) << m.type << "." << m.name << " never reflected";
}

// Reflects a fragment shader written to a temp file: `body` after "#version 460" and before a main() that
// writes `use` to the one output (so that what it reads is used).
Result<std::vector<ReflectedBlock>> reflectProbe(const std::string& name, const std::string& body,
                                                 const std::string& use) {
  const std::string path = ::testing::TempDir() + name;
  const std::string source =
      "#version 460\n" + body + "\nlayout(location = 0) out vec4 o;\nvoid main() { o = " + use + "; }\n";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return Result<std::vector<ReflectedBlock>>::fail(path + ": cannot write");
  std::fputs(source.c_str(), f);
  std::fclose(f);
  return reflectShaderBlocks(path, {});
}

// The test above fails when a shader's block drifts from the C++ struct: here present.frag's block with
// its members swapped and one added (so its size differs too).
TEST(ShadingParams, DriftFromTheCppStructsIsReported) {
  Result<std::vector<ReflectedBlock>> r =
      reflectProbe("params_drift.frag",
                   "struct PresentParams { uvec4 mode; vec4 display; vec4 extra; };\n"
                   "layout(push_constant) uniform PresentBlock { PresentParams present; };",
                   "present.display + vec4(present.mode) + present.extra");
  ASSERT_TRUE(r) << r.error();
  std::set<std::string> blocks, members;
  const std::vector<std::string> d = drift("params_drift.frag", *r, blocks, members);
  auto reported = [&](const std::string& what) {
    return std::any_of(d.begin(), d.end(),
                       [&](const std::string& line) { return line.find(what) != std::string::npos; });
  };
  EXPECT_TRUE(reported("PresentBlock is 48 bytes, PresentParams 32")) << ::testing::PrintToString(d);
  EXPECT_TRUE(reported("PresentParams.display at offset 16, C++ 0")) << ::testing::PrintToString(d);
  EXPECT_TRUE(reported("PresentParams.mode at offset 0, C++ 16")) << ::testing::PrintToString(d);
  EXPECT_TRUE(reported("PresentParams.extra is not in this test's table")) << ::testing::PrintToString(d);

  r = reflectProbe("params_unknown.frag", "layout(push_constant) uniform OwnBlock { vec4 x; } own;", "own.x");
  ASSERT_TRUE(r) << r.error();
  const std::vector<std::string> u = drift("params_unknown.frag", *r, blocks, members);
  ASSERT_EQ(u.size(), 1u);
  EXPECT_NE(u[0].find("block OwnBlock is not a struct of shading_params.h"), std::string::npos) << u[0];
}

// What the test above relies on: the reflection reports std140 offsets, not packed ones (a float before a
// vec4 leaves 12 bytes of padding, which a C++ struct of float + glm::vec4 would not).
TEST(ShadingParams, ReflectionReportsStd140Offsets) {
  Result<std::vector<ReflectedBlock>> r =
      reflectProbe("params_probe.frag",
                   "layout(std140, set = 0, binding = 0) uniform Probe { float a; vec4 b; vec2 c; float d; } probe;",
                   "probe.b + vec4(probe.a + probe.c.x + probe.d)");
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r->size(), 1u);
  std::map<std::string, int> offsets;
  for (const ReflectedBlock::Member& m : r->front().members) offsets[m.name] = m.offset;
  EXPECT_EQ(offsets["Probe.a"], 0);
  EXPECT_EQ(offsets["Probe.b"], 16);  // not 4: std140 aligns a vec4 to 16 bytes
  EXPECT_EQ(offsets["Probe.c"], 32);
  EXPECT_EQ(offsets["Probe.d"], 40);
  EXPECT_EQ(r->front().size, 44);  // the data size: up to the end of d, no padding to 16 after it
}

}  // namespace
}  // namespace diffenv
