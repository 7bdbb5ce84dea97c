// pyramid.cpp — planning the roughness pyramid, and its CPU build and lookup (mirrors of the GPU ones).
#include "renderer/cpu/pyramid.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "renderer/core/shading.h"

namespace diffenv {

namespace sh = shading;

uint64_t PyramidLayout::texelCount() const {
  uint64_t n = 0;
  for (size_t k = 1; k < levels.size(); ++k) n += uint64_t(levels[k].width + 2) * (levels[k].height + 2);
  return n;
}

uint64_t PyramidLayout::lookupCount() const {
  uint64_t n = 0;
  for (size_t k = 1; k < levels.size(); ++k)
    n += uint64_t(levels[k].width + 2) * (levels[k].height + 2) * levels[k].rings * levels[k].ringPoints;
  return n;
}

PyramidLayout planPyramid(int envW, int envH, const PyramidConfig& config) {
  PyramidLayout p;
  p.lodBias = config.lodBias;
  uint32_t n = std::clamp<uint32_t>(config.levels, 2, DE_PYRAMID_MAX_LEVELS);
  p.levels.resize(n);
  const double texel = DE_PI / std::max(envH, 1);
  for (uint32_t k = 1; k < n; ++k) {
    PyramidLevel& l = p.levels[k];
    l.t = sh::pyramidRoughness(double(k), double(n));
    double want = config.texelsPerCone / l.t;
    uint32_t w = config.minWidth;
    while (w < want && w < uint32_t(envW)) w *= 2;
    l.width = std::min<uint32_t>(w, std::max(envW, 1));
    l.height = std::max(1u, l.width / 2);
    double rings = std::ceil(2.0 * sh::coneHalfAngle(l.t) / texel);
    l.rings = uint32_t(std::clamp(rings, 2.0, double(config.maxRings)));
    l.ringPoints = 4 * l.rings;
  }
  // Shelf packing, widest levels first: rows as wide as the widest level.
  std::vector<uint32_t> order;
  for (uint32_t k = 1; k < n; ++k) order.push_back(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](uint32_t a, uint32_t b) { return p.levels[a].width > p.levels[b].width; });
  p.atlasWidth = p.levels[order.front()].width + 2;
  uint32_t x = 0, y = 0, rowHeight = 0;
  for (uint32_t k : order) {
    PyramidLevel& l = p.levels[k];
    if (x + l.width + 2 > p.atlasWidth) {
      y += rowHeight;
      x = 0;
      rowHeight = 0;
    }
    l.x0 = x + 1;
    l.y0 = y + 1;
    x += l.width + 2;
    rowHeight = std::max(rowHeight, l.height + 2);
  }
  p.atlasHeight = y + rowHeight;
  return p;
}

namespace {

struct CpuEnv {
  const Environment* env;
};

sh::vec3 cpuEnvLookup(const void* user, sh::vec3 dir, double lod) {
  return sampleEnvironment(*static_cast<const CpuEnv*>(user)->env, sh::dirToLatLong(dir), lod);
}

}  // namespace

std::vector<EnvLevel> buildPyramidCpu(const Environment& env, const PyramidLayout& layout, int threads) {
  std::vector<EnvLevel> out(layout.levels.size());
  const double envH = env.levels.at(0).height;
  int nThreads = threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency()));
  for (size_t k = 1; k < layout.levels.size(); ++k) {
    const PyramidLevel& l = layout.levels[k];
    EnvLevel& dst = out[k];
    dst.width = int(l.width);
    dst.height = int(l.height);
    dst.rgba.assign(size_t(l.width) * l.height * 4, 0.0f);
    auto work = [&](int first) {
      CpuEnv user{&env};
      sh::LookupContext ctx;
      ctx.env = cpuEnvLookup;
      ctx.user = &user;
      sh::ScopedLookup scope(ctx);
      for (int y = first; y < dst.height; y += nThreads)
        for (int x = 0; x < dst.width; ++x) {
          sh::vec3 axis = sh::latLongToDir(sh::vec2((x + 0.5) / dst.width, (y + 0.5) / dst.height));
          sh::vec3 c = sh::prefilterKernel(axis, l.t, l.rings, l.ringPoints, envH, layout.lodBias);
          float* q = &dst.rgba[(size_t(y) * dst.width + x) * 4];
          q[0] = float(c.x), q[1] = float(c.y), q[2] = float(c.z), q[3] = 1.0f;
        }
    };
    std::vector<std::thread> pool;
    for (int i = 0; i < nThreads; ++i) pool.emplace_back(work, i);
    for (auto& th : pool) th.join();
  }
  return out;
}

glm::dvec3 pyramidLookupCpu(const Environment& env, const PyramidLayout& layout, const std::vector<EnvLevel>& levels,
                            glm::dvec3 axis, double t) {
  const double n = double(layout.levels.size());
  glm::dvec2 uv = sh::dirToLatLong(axis);
  double level = std::min(sh::pyramidLevel(t, n), n - 1.0);
  uint32_t k0 = uint32_t(std::floor(level));
  uint32_t k1 = std::min<uint32_t>(k0 + 1, uint32_t(n) - 1);
  double t0 = sh::pyramidRoughness(k0, n), t1 = sh::pyramidRoughness(k1, n);
  double w = t1 > t0 ? std::clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
  glm::dvec3 a = k0 == 0 ? sampleLevel(env.levels[0], uv) : sampleLevel(levels[k0], uv);
  glm::dvec3 b = sampleLevel(levels[k1], uv);
  return a * (1.0 - w) + b * w;
}

}  // namespace diffenv
