// reload.h — shader hot reload: watch shaders/ for changes, recompile the affected stages.
#pragma once
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "app/viewer/presenter.h"
#include "renderer/gpu/pipelines.h"

namespace diffenv {

struct ShaderWatch {
  struct Stamp {
    std::filesystem::file_time_type mtime{};
    uintmax_t size = 0;
    bool exists = false;
  };
  std::string dir;                      // "" = not watching
  std::map<std::string, Stamp> stamps;  // paths relative to dir: *.vert, *.frag, *.comp, shared/*
  double nextPoll = 0.0;
};

// Watches `dir` if it is a folder (else returns a watch that does nothing).
ShaderWatch createShaderWatch(const std::string& dir);
// Files (relative names) that changed, appeared or vanished since the last poll; polls at most every
// `interval` seconds of `now`.
std::vector<std::string> pollShaderChanges(ShaderWatch& w, double now, double interval = 0.5);

// The SPIR-V the renderer and the presenter run now.
struct ShaderCache {
  ShaderSet scene;
  PresentShaders present;
};

struct Recompiled {
  ShaderCache shaders;                  // `current` with the affected stages replaced
  bool scene = false, present = false;  // which pipelines need rebuilding
  std::string error;                    // non-empty: compile failed (glslang log), nothing should change
  std::vector<std::string> ignored;     // changed stage files no pipeline here is built from (prefilter.comp)
};

// Recompiles the stages that `changed` affects (all of them when a shared/ file changed).
Recompiled recompileChanged(const std::string& dir, const std::vector<std::string>& changed,
                            const ShaderCache& current);

}  // namespace diffenv
