// test_environment.h — for tests: an environment map made from a function of the direction (and the lat-long
// coordinate) at each texel centre.
#pragma once
#include <functional>

#include <glm/glm.hpp>

#include "renderer/core/shading.h"
#include "renderer/io/environment.h"

namespace diffenv {

// Level 0 only, w x h, alpha 1; buildMips(env) adds the mips where lookups at a LOD need them.
inline Environment environmentFrom(int w, int h, const std::function<glm::dvec3(glm::dvec3 dir, glm::dvec2 uv)>& f) {
  Environment env;
  env.levels.resize(1);
  EnvLevel& l = env.levels[0];
  l.width = w;
  l.height = h;
  l.rgba.resize(size_t(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec2 uv((x + 0.5) / w, (y + 0.5) / h);
      const glm::dvec3 c = f(shading::latLongToDir(uv), uv);
      float* p = &l.rgba[(size_t(y) * w + x) * 4];
      p[0] = float(c.x), p[1] = float(c.y), p[2] = float(c.z), p[3] = 1.0f;
    }
  return env;
}

}  // namespace diffenv
