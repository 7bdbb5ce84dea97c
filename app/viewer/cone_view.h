// cone_view.h — the cone view: a clicked pixel's r, b, cone and sample directions on a lat-long inset.
//
// The geometry comes from the kernel's own functions (shaders/shared/kernel.glsl through
// renderer/core/shading.h), with the shader's pixel seed and frame indices: the dots are the directions
// the estimator looked up at that pixel.
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/core/settings.h"
#include "renderer/cpu/pick.h"
#include "renderer/io/environment.h"

namespace diffenv {

struct ConeSamples {
  std::vector<glm::dvec3> dirs;  // frame-major: frame 0's perFrame directions first
  uint32_t perFrame = 0;         // samplesForRoughness of the pixel (1 for the mirror)
  uint32_t frames = 0;           // frames 0 .. frames-1 are in dirs
  bool lookupOnly = false;       // prefiltered: one pyramid lookup along b, no samples
};

// The directions the estimator `shading.method` used at target pixel (px, py) over frames [0, frames)
// (at most maxDirs in all: fewer frames then, at least one). envHeight: the GPU environment's height.
ConeSamples coneSampleDirections(const PixelShading& p, const ShadingSettings& shading, uint32_t px, uint32_t py,
                                 uint32_t frames, double envHeight, size_t maxDirs);

// The cone's rim (angle halfAngle from b) in lat-long (u, v) in [0, 1]^2, `points` points, split into
// polylines where it wraps around u = 0 / 1 (a rim around a pole is one open line across the inset).
std::vector<std::vector<glm::dvec2>> coneOutline(glm::dvec3 b, double halfAngle, int points);

// The environment as w x h packed display colours (ImGui's IM_COL32 layout: R in the low byte), from the
// mip level nearest that size, through the kernel's displayColor.
std::vector<uint32_t> environmentThumbnail(const Environment& env, int w, int h, const DisplaySettings& display);

// What the viewer keeps for the cone view.
struct ConeView {
  bool picked = false;
  double fx = 0.5, fy = 0.5;  // the clicked point as a fraction of the window (survives resizes)
  uint32_t px = 0, py = 0;    // ... as a pixel of the target it was last computed for
  PixelShading point;
  uint32_t method = 0;  // the estimator drawn at that pixel (its side of the split view)
  ConeSamples samples;
  std::string key;  // what point/samples were computed for
  bool pressOutsideUi = false;
  float pressX = 0, pressY = 0;
  glm::mat4 pressView{0.0f};    // the camera drawn when the button went down
  std::vector<uint32_t> thumb;  // environmentThumbnail
  std::string thumbKey;
};

}  // namespace diffenv
