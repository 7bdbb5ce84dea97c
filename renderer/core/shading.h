// shading.h — the shared shading source (shaders/shared/kernel.glsl) compiled as C++ in double precision.
//
// The same functions the fragment shader runs, same names, so the CPU mirrors the GPU function for
// function. Lookups go through a per-thread LookupContext that the caller installs (ScopedLookup).
#pragma once
#include <cstdint>
#include <glm/glm.hpp>

#include "shading_params.h"

namespace diffenv::shading {

using real = double;
using vec2 = glm::dvec2;
using vec3 = glm::dvec3;
using vec4 = glm::dvec4;
using mat3 = glm::dmat3;
using uint = std::uint32_t;
using namespace glm;

// What kernel.glsl's pyramid functions read (lookups.glsl on the GPU; renderer/cpu/pyramid.h: CpuPyramid).
class PyramidAccess {
 public:
  virtual ~PyramidAccess() = default;
  virtual uint levels() const = 0;
  virtual real levelT(uint k) const = 0;
  virtual vec4 grid(uint k) const = 0;
  virtual vec3 sample(vec2 uv, uint k) const = 0;
  virtual vec3 node(uint k, int j, int i) const = 0;
};

// What envLookup and the pyramid functions read on this thread.
struct LookupContext {
  vec3 (*env)(const void* user, vec3 dir, real lod) = nullptr;
  const void* user = nullptr;
  const PyramidAccess* pyramid = nullptr;
};

// Installs a context for the current thread for the lifetime of the object.
class ScopedLookup {
 public:
  explicit ScopedLookup(const LookupContext& ctx);
  ~ScopedLookup();
  ScopedLookup(const ScopedLookup&) = delete;
  ScopedLookup& operator=(const ScopedLookup&) = delete;

 private:
  const LookupContext* previous_;
};

vec3 envLookup(vec3 dir, real lod);
uint pyramidLevels();
real pyramidT(uint k);
vec4 pyramidGrid(uint k);
vec3 pyramidSample(vec2 uv, uint k);
vec3 pyramidNode(uint k, int j, int i);

// Internal linkage: every translation unit gets its own copy, as every shader does.
namespace {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include "kernel.glsl"
#pragma GCC diagnostic pop
}  // namespace

}  // namespace diffenv::shading
