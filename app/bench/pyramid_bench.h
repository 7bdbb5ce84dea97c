// pyramid_bench.h — the bench's pyramid figures: the levels a scene needs built from scratch, all of t in
// [0, 1], the mirror frame every figure is a ratio to, and the prefiltered estimator's two frame costs.
#pragma once
#include <cstdint>
#include <string>

#include "app/bench/gpu.h"
#include "app/bench/report.h"
#include "renderer/core/settings.h"
#include "renderer/gpu/renderer.h"

namespace diffenv {

// The pyramid reset, then the levels `shading` needs in the renderer's scene built to the end: the wall
// time a user waits for (spectra, plan, build, upload), memory, nodes and the levels (t, grid, ms).
BenchInfo::PyramidInfo benchScenePyramid(Renderer& r, const std::string& env, const std::string& scene,
                                         const ShadingSettings& shading);
// The same for the default scene's levels (the built-in sphere's material).
BenchInfo::PyramidInfo benchDefaultPyramid(Renderer& r, const std::string& env);
// Every level t in [0, 1] needs (texels evenly over [0, 1], spaced by their error).
BenchInfo::PyramidInfo benchAllRoughness(Renderer& r, const std::string& env);

// The headless mirror frame (`render --roughness 0 --size WxH --frames 40 --time`): the default sphere at
// t = 0 in the renderer's environment; median GPU ms. Leaves the sphere as the renderer's scene.
double mirrorFrameMs(Renderer& r, uint32_t width, uint32_t height, uint32_t frames);

// Prefiltered first frames: each timed frame restarts the running mean (the pyramid's lookup alone).
FrameTiming timeFirstFrames(Renderer& r, const FrameInputs& in, uint32_t warmup, uint32_t frames);
// Frames that fit in budgetMs when the first costs firstMs and the others correctedMs: in [1, cap].
uint32_t prefilteredFramesWithin(double budgetMs, double firstMs, double correctedMs, uint32_t cap);

}  // namespace diffenv
