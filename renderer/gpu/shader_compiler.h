// shader_compiler.h — GLSL source to SPIR-V at run time with the glslang library (shader hot reload), and
// glslang's reflection of the parameter blocks (the layout test).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/core/result.h"
#include "renderer/gpu/pipelines.h"

namespace diffenv {

enum class ShaderStage { Vertex, Fragment, Compute };

// The stage a file name says (.vert, .frag, .comp); fails for anything else.
Result<ShaderStage> stageOfPath(const std::string& path);

// Compiles GLSL 4.60 for Vulkan 1.2 (SPIR-V 1.5), as the build's glslangValidator does. `name` is
// used in messages and as the includer for "..." includes, which are looked up next to `name`, then
// in each of `includeDirs`. On failure the error is the glslang log ("ERROR: name:line: ..."), which
// names the file.
Result<std::vector<uint32_t>> compileGlsl(const std::string& source, ShaderStage stage, const std::string& name,
                                          const std::vector<std::string>& includeDirs);

// Reads and compiles one file; includes from its folder, then `includeDirs`.
Result<std::vector<uint32_t>> compileShaderFile(const std::string& path, const std::vector<std::string>& includeDirs);

// A uniform or push-constant block as glslang's reflection lays it out: its members' byte offsets under
// std140 (uniform buffers) or std430 (push constants), which the C++ structs must match.
struct ReflectedBlock {
  std::string name;  // the block's name, e.g. "FrameBlock"
  int size = 0;      // bytes
  struct Member {
    std::string name;  // its path in the block, e.g. "frame.viewProj"
    int offset = 0;    // bytes from the block's start
  };
  std::vector<Member> members;  // every member, used by the shader or not
};
// Compiles `path` as compileShaderFile does and reflects its blocks (renderer/gpu/params_test.cpp).
Result<std::vector<ReflectedBlock>> reflectShaderBlocks(const std::string& path,
                                                        const std::vector<std::string>& includeDirs);

// The renderer's stages compiled from `shaderDir` (scene.vert, shade.frag, background.vert/.frag,
// includes from shaderDir/shared). The error names the first file that failed.
Result<ShaderSet> compileShaderSet(const std::string& shaderDir);

// The first `maxLines` lines of a log, for showing it in a small panel.
std::string firstLines(const std::string& log, int maxLines);

}  // namespace diffenv
