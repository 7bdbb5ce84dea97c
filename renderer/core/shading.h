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

// What envLookup / pyramidLookup read on this thread.
struct LookupContext {
  vec3 (*env)(const void* user, vec3 dir, real lod) = nullptr;
  vec3 (*pyramid)(const void* user, vec3 axis, real t) = nullptr;
  const void* user = nullptr;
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
vec3 pyramidLookup(vec3 axis, real t);

// Internal linkage: every translation unit gets its own copy, as every shader does.
namespace {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#include "kernel.glsl"
#pragma GCC diagnostic pop
}  // namespace

}  // namespace diffenv::shading
