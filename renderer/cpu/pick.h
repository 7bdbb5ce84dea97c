// pick.h — one pixel's shading point as shade.frag sees it: hit, normal, view ray, r, t and the cone axis b.
#pragma once
#include <glm/glm.hpp>

#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
#include "renderer/cpu/bvh.h"

namespace diffenv {

struct PixelShading {
  bool hit = false;          // false: the ray sees the environment (background)
  glm::dvec3 ray{0.0};       // unit direction through the pixel centre
  glm::dvec3 position{0.0};  // the hit (world space)
  // The directions below are in the environment map's frame (kernel.glsl envFromWorld: world space turned
  // by --env-rotation), as shadeDiffused computes them, so they index the lat-long map directly.
  glm::dvec3 normal{0.0};      // the viewer-facing shading normal (faceViewer)
  glm::dvec3 view{0.0};        // unit view ray, eye -> point
  glm::dvec3 reflection{0.0};  // eq 1
  double roughness = 0.0;      // t of the roughness source at the hit
  glm::dvec3 axis{0.0};        // eq 3, the cone axis b (= r for t = 0)
  double halfAngle = 0.0;      // eq 4, t pi/2
};

// The shading point of pixel (px, py) of a width x height image (pixel centres at + 0.5, row 0 at the top),
// computed exactly as renderReference and shade.frag do, with the kernel's own functions.
PixelShading shadePixel(const Scene& scene, const Bvh& bvh, const CameraMatrices& camera, int width, int height, int px,
                        int py, const ShadingSettings& shading);

}  // namespace diffenv
