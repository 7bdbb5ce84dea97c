// reload.cpp — mtime/size polling of the shader folder and recompilation with renderer/shader_compiler.
#include "app/viewer/reload.h"

#include "renderer/gpu/shader_compiler.h"

namespace diffenv {

namespace fs = std::filesystem;

namespace {

bool isStageFile(const fs::path& p) {
  std::string e = p.extension().string();
  return e == ".vert" || e == ".frag" || e == ".comp";
}

std::map<std::string, ShaderWatch::Stamp> scan(const std::string& dir) {
  std::map<std::string, ShaderWatch::Stamp> out;
  std::error_code ec;
  auto add = [&](const fs::path& p, const std::string& rel) {
    ShaderWatch::Stamp s;
    s.mtime = fs::last_write_time(p, ec);
    s.size = ec ? 0 : fs::file_size(p, ec);
    s.exists = !ec;
    out[rel] = s;
  };
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_regular_file(ec) && isStageFile(e.path())) add(e.path(), e.path().filename().string());
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "shared", ec))
    if (e.is_regular_file(ec)) add(e.path(), "shared/" + e.path().filename().string());
  return out;
}

}  // namespace

ShaderWatch createShaderWatch(const std::string& dir) {
  ShaderWatch w;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return w;
  w.dir = dir;
  w.stamps = scan(dir);
  return w;
}

std::vector<std::string> pollShaderChanges(ShaderWatch& w, double now, double interval) {
  std::vector<std::string> changed;
  if (w.dir.empty() || now < w.nextPoll) return changed;
  w.nextPoll = now + interval;
  auto next = scan(w.dir);
  for (const auto& [name, stamp] : next) {
    auto it = w.stamps.find(name);
    if (it == w.stamps.end() || it->second.mtime != stamp.mtime || it->second.size != stamp.size)
      changed.push_back(name);
  }
  for (const auto& [name, stamp] : w.stamps)
    if (!next.count(name)) changed.push_back(name);  // deleted (or mid-rename by an editor)
  w.stamps = std::move(next);
  return changed;
}

Recompiled recompileChanged(const std::string& dir, const std::vector<std::string>& changed,
                            const ShaderCache& current) {
  Recompiled out;
  out.shaders = current;
  bool all = false;
  for (const std::string& c : changed) all = all || c.rfind("shared/", 0) == 0;
  struct Slot {
    const char* file;
    std::vector<uint32_t>* spirv;
    bool* pipeline;
  } slots[] = {{"scene.vert", &out.shaders.scene.sceneVert, &out.scene},
               {"shade.frag", &out.shaders.scene.shadeFrag, &out.scene},
               {"background.vert", &out.shaders.scene.backgroundVert, &out.scene},
               {"background.frag", &out.shaders.scene.backgroundFrag, &out.scene},
               {"present.vert", &out.shaders.present.vert, &out.present},
               {"present.frag", &out.shaders.present.frag, &out.present}};
  for (const std::string& c : changed) {
    bool known = c.rfind("shared/", 0) == 0;
    for (const Slot& s : slots) known = known || c == s.file;
    if (!known) out.ignored.push_back(c);
  }
  const std::vector<std::string> includes = {(fs::path(dir) / "shared").string()};
  for (const Slot& s : slots) {
    bool affected = all;
    for (const std::string& c : changed) affected = affected || c == s.file;
    if (!affected) continue;
    Result<std::vector<uint32_t>> r = compileShaderFile((fs::path(dir) / s.file).string(), includes);
    if (!r) {
      out.error = r.error();
      out.scene = out.present = false;
      out.shaders = current;
      return out;
    }
    *s.spirv = r.take();
    *s.pipeline = true;
  }
  return out;
}

}  // namespace diffenv
