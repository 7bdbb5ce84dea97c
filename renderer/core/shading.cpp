// shading.cpp — the per-thread lookup context behind the C++ build of kernel.glsl.
#include "renderer/core/shading.h"

#include <stdexcept>

namespace diffenv::shading {

namespace {
thread_local const LookupContext* g_context = nullptr;
}

ScopedLookup::ScopedLookup(const LookupContext& ctx) : previous_(g_context) { g_context = &ctx; }
ScopedLookup::~ScopedLookup() { g_context = previous_; }

vec3 envLookup(vec3 dir, real lod) {
  if (!g_context || !g_context->env) throw std::logic_error("envLookup without a LookupContext");
  return g_context->env(g_context->user, dir, lod);
}

namespace {
const PyramidAccess& pyramid() {
  if (!g_context || !g_context->pyramid) throw std::logic_error("a pyramid lookup without a LookupContext pyramid");
  return *g_context->pyramid;
}
}  // namespace

uint pyramidLevels() { return pyramid().levels(); }
real pyramidT(uint k) { return pyramid().levelT(k); }
vec4 pyramidGrid(uint k) { return pyramid().grid(k); }
vec3 pyramidSample(vec2 uv, uint k) { return pyramid().sample(uv, k); }
vec3 pyramidNode(uint k, int j, int i) { return pyramid().node(k, j, i); }

}  // namespace diffenv::shading
