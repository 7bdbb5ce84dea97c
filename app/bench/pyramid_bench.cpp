// pyramid_bench.cpp — pyramid builds from scratch, the mirror frame, prefiltered first frames.
#include "app/bench/pyramid_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>

#include "app/bench/bench.h"
#include "renderer/core/camera.h"
#include "shading_params.h"

namespace diffenv {

namespace {

BenchInfo::PyramidInfo build(Renderer& r, const std::string& env, const std::string& scene,
                             const std::function<void()>& request) {
  setPyramidQuality(r, r.pyramidQuality);  // from scratch: no levels, no spectra
  const auto t0 = std::chrono::steady_clock::now();
  request();
  stepPyramid(r, -1.0);
  const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  BenchInfo::PyramidInfo p;
  p.env = env;
  p.scene = scene;
  p.envW = r.hostEnv->levels[0].width;
  p.envH = r.hostEnv->levels[0].height;
  p.levels = r.pyramid.wanted.size();
  p.atlasW = r.pyramid.atlas.width;
  p.atlasH = r.pyramid.atlas.height;
  p.mb = double(gpuPyramidBytes(r.pyramid)) / 1048576.0;
  p.buildMs = pyramidBuildMs(r);
  p.wallMs = wall;
  for (const GpuPyramidLevel& l : r.pyramid.levels) p.nodes += l.grid.nodes();
  p.detail = describeGpuPyramid(r.pyramid);
  return p;
}

}  // namespace

BenchInfo::PyramidInfo benchScenePyramid(Renderer& r, const std::string& env, const std::string& scene,
                                         const ShadingSettings& shading) {
  return build(r, env, scene, [&] { requestPyramid(r, pyramidNeedsFor(r, shading)); });
}

BenchInfo::PyramidInfo benchDefaultPyramid(Renderer& r, const std::string& env) {
  ShadingSettings s;  // the default: the material's roughness
  const PyramidNeeds needs = pyramidNeeds(summarizeRoughness(makeSphereScene()), s);
  return build(r, env, "default", [&] { requestPyramid(r, needs); });
}

BenchInfo::PyramidInfo benchAllRoughness(Renderer& r, const std::string& env) {
  PyramidNeeds all;
  all.textured.lo = 0.0;
  all.textured.hi = 1.0;
  for (int i = 0; i <= 255; ++i) all.textured.values.push_back({i / 255.0, 1.0 / 256.0});
  return build(r, env, "all t in [0, 1]", [&] { requestPyramid(r, all); });
}

double mirrorFrameMs(Renderer& r, uint32_t width, uint32_t height, uint32_t frames) {
  Scene sphere = makeSphereScene();
  setScene(r, sphere);
  ensureTargetSize(r, width, height);
  ShadingSettings s;
  s.roughnessMode = RoughnessMode::Uniform;
  s.uniformRoughness = 0.0f;
  FrameInputs in{cameraMatrices(defaultCamera(sphere), int(width), int(height)), s};
  renderFrames(r, in, 2);  // warm-up
  return medianOf(renderFrames(r, in, frames));
}

FrameTiming timeFirstFrames(Renderer& r, const FrameInputs& in, uint32_t warmup, uint32_t frames) {
  for (uint32_t i = 0; i < std::max(1u, warmup); ++i) renderFrames(r, in, 1);
  FrameTiming t;
  const auto t0 = std::chrono::steady_clock::now();
  for (uint32_t i = 0; i < std::max(1u, frames); ++i) t.ms.push_back(renderFrames(r, in, 1).front());
  t.wallMsPerFrame =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() / double(t.ms.size());
  return t;
}

uint32_t prefilteredFramesWithin(double budgetMs, double firstMs, double correctedMs, uint32_t cap) {
  if (!(correctedMs > 0.0) || budgetMs <= firstMs) return 1;
  return std::clamp<uint32_t>(1u + uint32_t(std::floor((budgetMs - firstMs) / correctedMs)), 1u, std::max(1u, cap));
}

}  // namespace diffenv
