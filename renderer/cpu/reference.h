// reference.h — the CPU ground truth: the exact expectation of the paper's kernel at every pixel.
#pragma once
#include <atomic>
#include <functional>

#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
#include "renderer/cpu/raster.h"
#include "renderer/io/environment.h"
#include "renderer/io/image_io.h"

namespace diffenv {

struct ReferenceOptions {
  int width = 320;
  int height = 180;
  int threads = 0;                                // 0: all hardware threads
  double samplesPerTexel = 2.0;                   // quadrature density: nodes per level-0 texel spacing along each axis
  std::function<void(double fraction)> progress;  // called from the calling thread, now and then
  // When *cancel turns true the pixels not yet started are left out and renderReference returns an empty
  // (0 x 0) image (the workers finish the 8 pixels they are on); a progress callback that throws is another
  // way out (the exception reaches the caller).
  const std::atomic<bool>* cancel = nullptr;
  // The rasteriser's sub-pixel grid: the device's VkPhysicalDeviceLimits::subPixelPrecisionBits where it is
  // known, lavapipe's 8 by default (the reference itself runs without Vulkan).
  int subPixelBits = kLavapipeSubPixelBits;
  // A reduced grid of a bigger frame (the error view): output pixel (x, y) is then pixel (gridK x +
  // gridOffset, gridK y + gridOffset) of a targetWidth x targetHeight frame seen through the camera, and
  // is covered exactly when the rasteriser covers that pixel of the frame. 0: the output is the frame.
  int targetWidth = 0, targetHeight = 0;
  int gridK = 1, gridOffset = 0;
};

// Finds what each pixel centre (x + 0.5, y + 0.5) shows as the device's rasteriser does (raster.h: the
// same pixels covered, the nearest depth, back faces of single-sided materials culled), meets the plane
// of that triangle with the ray through the centre (the camera's matrices, double precision),
// interpolates normal, UV and tangent with those barycentrics, evaluates the normal map, roughness source and
// tint exactly as the shader does (shadingPoint) and integrates the kernel of kernel.glsl over
// (theta, phi) with a deterministic quadrature on bilinear level-0 lookups. Misses see the environment
// along the ray, blurred by the kernel at shading.backgroundRoughness about it (or black, alpha 0, without
// background). Alpha is 1 on the model.
ImageRGBA renderReference(const Scene& scene, const Environment& env, const CameraMatrices& camera,
                          const ShadingSettings& shading, const ReferenceOptions& options);

// The exact kernel expectation for one shading point: axis b, roughness t.
glm::dvec3 kernelExpectation(const Environment& env, glm::dvec3 axis, double t, double samplesPerTexel);

// The same with kernel.glsl's clampLuminance applied to every lookup (maxLum 0: off); `nodeCount`,
// when given, receives the number of quadrature nodes used.
glm::dvec3 kernelExpectationClamped(const Environment& env, glm::dvec3 axis, double t, double samplesPerTexel,
                                    double maxLum, long* nodeCount);

// textureLod(tex, uv, 0) of a material texture with a linear sampler, as the GPU computes it (Vulkan's
// x = u w - 0.5, wrap per axis, UNORM texel / 255; an sRGB texture decoded per texel before filtering, as
// srgbToLinear16, the GPU copy).
// One-channel textures give (r, r, r, 1).
glm::dvec4 sampleTexture(const Texture& tex, glm::dvec2 uv);
double sampleRoughnessTexture(const Texture& tex, glm::dvec2 uv);  // its first channel

// Roughness of a surface point as shade.frag computes it: the material's offset + factor x texture (at the
// roughness slot's transformed UV, of the set it names: `uv1` for TEXCOORD_1), or the uniform/checker source
// of `s` at `uv` (TEXCOORD_0 or the fallback).
double hitRoughness(const Scene& scene, const Primitive& prim, glm::dvec2 uv, glm::dvec2 uv1, const ShadingSettings& s);
inline double hitRoughness(const Scene& scene, const Primitive& prim, glm::dvec2 uv, const ShadingSettings& s) {
  return hitRoughness(scene, prim, uv, uv, s);
}

// Whether shade.frag normal-maps `prim`: normal maps on, its material has one and it has tangents.
bool normalMapped(const Scene& scene, const Primitive& prim, const ShadingSettings& s);

// A ray hit's interpolated attributes, as the rasteriser hands them to shade.frag (barycentric weights
// of triangle `triangle` of `prim`: 1 - b1 - b2, b1, b2); the tangent is 0 where `prim` has none, uv1 where
// it has no TEXCOORD_1 (Primitive::uv1).
struct SurfacePoint {
  glm::dvec3 position{0.0}, normal{0.0};
  glm::dvec2 uv{0.0}, uv1{0.0};
  glm::dvec4 tangent{0.0};
};
SurfacePoint interpolateHit(const Primitive& prim, uint32_t triangle, double b1, double b2);

// What shade.frag computes from its inputs before the kernel, for view ray v (unit, eye -> point).
struct ShadingPoint {
  glm::dvec3 n{0.0};     // the unit shading normal: normal-mapped where on, reversed on a back face
  glm::dvec2 uv{0.0};    // TEXCOORD_0, or the spherical fallback
  glm::dvec2 uv1{0.0};   // TEXCOORD_1 where the primitive has it (Primitive::uv1), else uv
  double t = 0.0;        // roughness
  glm::dvec3 tint{1.0};  // what the reflection is multiplied by (1 without --tint)
};
ShadingPoint shadingPoint(const Scene& scene, const Primitive& prim, const SurfacePoint& sp, bool frontFace,
                          glm::dvec3 v, const ShadingSettings& s);

}  // namespace diffenv
