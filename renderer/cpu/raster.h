// raster.h — the device's rasterisation rule on the CPU: which triangle each pixel centre of a frame shows.
//
// The reference (reference.cpp) finds its primary hits here, so that it covers exactly the pixels the GPU
// covers: clip-space positions computed in float as shaders/scene.vert does, clipped to the depth range
// [0, w] as the device clips, divided and mapped by the viewport in float, snapped to the device's
// sub-pixel grid (VkPhysicalDeviceLimits::subPixelPrecisionBits), tested at pixel centres with exact
// integer edge functions and the top-left fill rule, back faces of single-sided materials culled by the
// snapped area's sign, and the nearest depth kept (VK_COMPARE_OP_LESS, first drawn wins a tie).
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/core/scene.h"

namespace diffenv {

// Mesa's lavapipe (llvmpipe) snaps to 1/256 pixel. The Vulkan minimum is 4.
inline constexpr int kLavapipeSubPixelBits = 8;

// The pixels to rasterise: a viewport of targetWidth x targetHeight pixels, sampled at its pixels
// (k i + offset, k j + offset) for i < width, j < height (k = 1, offset = 0: every pixel).
struct RasterGrid {
  int targetWidth = 0, targetHeight = 0;
  int k = 1, offset = 0;
  int width = 0, height = 0;
  static RasterGrid full(int w, int h) { return RasterGrid{w, h, 1, 0, w, h}; }
};

// What a sample shows: the triangle whose fragment won the depth test, or none.
struct RasterHit {
  int primitive = -1;      // index into Scene::primitives; -1: nothing covers the sample
  int triangle = -1;       // within the primitive
  bool frontFace = false;  // counter-clockwise on screen (Vulkan's VK_FRONT_FACE_COUNTER_CLOCKWISE)
  float depth = 1.0f;      // window z, as the depth buffer holds it
  bool hit() const { return primitive >= 0; }
};

// The nearest fragment at every sample of `grid` (row-major, grid.width x grid.height), primitives drawn in
// scene order as recordDraws draws them, with viewProj exactly as the GPU's FrameParams hold it.
std::vector<RasterHit> rasterizeScene(const Scene& scene, const glm::mat4& viewProj, const RasterGrid& grid,
                                      int subPixelBits = kLavapipeSubPixelBits);

}  // namespace diffenv
