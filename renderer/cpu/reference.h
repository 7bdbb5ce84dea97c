// reference.h — the CPU ground truth: the exact expectation of the paper's kernel at every pixel.
#pragma once
#include <functional>

#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
#include "renderer/io/environment.h"
#include "renderer/io/image_io.h"

namespace diffenv {

struct ReferenceOptions {
  int width = 320;
  int height = 180;
  int threads = 0;                                // 0: all hardware threads
  double samplesPerTexel = 2.0;                   // quadrature density: nodes per level-0 texel spacing along each axis
  std::function<void(double fraction)> progress;  // called from the calling thread, now and then
};

// Traces one ray through each pixel centre (x + 0.5, y + 0.5) with the camera's matrices, finds the
// nearest triangle (front faces only unless the material is double-sided, as the rasteriser culls),
// interpolates normal and UV with barycentrics, evaluates the roughness source exactly as the shader
// does and integrates the kernel of kernel.glsl over (theta, phi) with a deterministic quadrature on
// bilinear level-0 lookups. Misses see the environment along the ray (or black, alpha 0, without
// background). Alpha is 1 on the model.
ImageRGBA renderReference(const Scene& scene, const Environment& env, const CameraMatrices& camera,
                          const ShadingSettings& shading, const ReferenceOptions& options);

// The exact kernel expectation for one shading point: axis b, roughness t.
glm::dvec3 kernelExpectation(const Environment& env, glm::dvec3 axis, double t, double samplesPerTexel);

// The same with kernel.glsl's clampLuminance applied to every lookup (maxLum 0: off); `nodeCount`,
// when given, receives the number of quadrature nodes used.
glm::dvec3 kernelExpectationClamped(const Environment& env, glm::dvec3 axis, double t, double samplesPerTexel,
                                    double maxLum, long* nodeCount);

// textureLod(tex, uv, 0) of a roughness texture with a linear sampler, as the GPU computes it
// (Vulkan's x = u w - 0.5, wrap per axis, UNORM texel / 255).
double sampleRoughnessTexture(const RoughnessTexture& tex, glm::dvec2 uv);

// Roughness of a surface point as shade.frag computes it: the material's factor x texture, or the
// uniform/checker source of `s`, at the point's UV.
double hitRoughness(const Scene& scene, const Primitive& prim, glm::dvec2 uv, const ShadingSettings& s);

// A ray hit's interpolated attributes, as the rasteriser hands them to shade.frag (barycentric weights
// of triangle `triangle` of `prim`: 1 - b1 - b2, b1, b2).
struct SurfacePoint {
  glm::dvec3 position{0.0}, normal{0.0};
  glm::dvec2 uv{0.0};
};
SurfacePoint interpolateHit(const Primitive& prim, uint32_t triangle, double b1, double b2);

}  // namespace diffenv
