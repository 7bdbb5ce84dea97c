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

vec3 pyramidLookup(vec3 axis, real t) {
  if (!g_context || !g_context->pyramid) throw std::logic_error("pyramidLookup without a LookupContext");
  return g_context->pyramid(g_context->user, axis, t);
}

}  // namespace diffenv::shading
