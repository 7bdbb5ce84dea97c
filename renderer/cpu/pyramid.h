// pyramid.h — the roughness pyramid: the environment prefiltered with the paper's kernel at a ladder of t.
//
// Level 0 is t = 0 (the environment itself); level k >= 1 holds F_t(b) = E[L(d)] for t = (k/(n-1))^2
// at every axis b of a lat-long map whose resolution follows the cone's width. All levels share one
// RGBA16F atlas; a lookup blends the two levels around t (lookups.glsl: pyramidLookup).
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/io/environment.h"

namespace diffenv {

struct PyramidConfig {
  uint32_t levels = 32;       // including level 0; at most DE_PYRAMID_MAX_LEVELS
  double texelsPerCone = 96;  // level width ~ texelsPerCone / t, capped by the environment's width
  uint32_t minWidth = 32;
  uint32_t maxRings = 8;  // nAlpha of prefilterKernel; rings ~ 2 per level-0 texel of cone half-angle
  double lodBias = -1.0;  // build lookups one mip finer than the node spacing
};

struct PyramidLevel {
  double t = 0.0;
  uint32_t x0 = 0, y0 = 0;         // interior origin in the atlas (the border starts one texel before)
  uint32_t width = 0, height = 0;  // interior size
  uint32_t rings = 0, ringPoints = 0;
};

struct PyramidLayout {
  uint32_t atlasWidth = 0, atlasHeight = 0;
  double lodBias = 0.0;              // added to every build lookup's mip level (PyramidConfig::lodBias)
  std::vector<PyramidLevel> levels;  // levels[0] stands for the environment (no atlas rect)
  uint64_t texelCount() const;       // atlas texels written, borders included
  uint64_t lookupCount() const;      // environment lookups the build performs (an upper bound)
};

// Plans level roughness, sizes, quadrature and atlas placement for an environment of envW x envH.
PyramidLayout planPyramid(int envW, int envH, const PyramidConfig& config = {});

// The CPU build of the same pyramid (kernel.glsl's prefilterKernel in double), for tests: one
// EnvLevel per level (levels[0] empty), each with its interior only.
std::vector<EnvLevel> buildPyramidCpu(const Environment& env, const PyramidLayout& layout, int threads = 0);

// Mirror of lookups.glsl's pyramidLookup over the CPU build.
glm::dvec3 pyramidLookupCpu(const Environment& env, const PyramidLayout& layout, const std::vector<EnvLevel>& levels,
                            glm::dvec3 axis, double t);

}  // namespace diffenv
