// cone_view.cpp — the cone view's geometry: the estimator's sample directions, the cone's rim, the inset.
#include "app/viewer/cone_view.h"

#include <algorithm>
#include <cmath>

#include "renderer/core/shading.h"

namespace diffenv {

namespace sh = shading;

ConeSamples coneSampleDirections(const PixelShading& p, const ShadingSettings& shading, uint32_t px, uint32_t py,
                                 uint32_t frames, double envHeight, size_t maxDirs) {
  ConeSamples out;
  if (!p.hit) return out;
  const double t = p.roughness;
  if (t <= 0.0) {  // the mirror: one lookup along r in every frame
    out.perFrame = 1;
    out.frames = 1;
    out.dirs.push_back(p.reflection);
    return out;
  }
  if (shading.method == DE_METHOD_PREFILTERED) {
    out.lookupOnly = true;
    return out;
  }
  const sh::Frame f = sh::frameFromAxis(p.axis);
  const uint32_t n = sh::samplesForRoughness(t, std::max(1u, shading.samples), envHeight);
  const uint32_t pixel = sh::pixelSeed(px, py, shading.seed);
  out.perFrame = n;
  out.frames = uint32_t(std::clamp<size_t>(maxDirs / n, 1, std::max(1u, frames)));
  out.dirs.reserve(size_t(out.frames) * n);
  for (uint32_t k = 0; k < out.frames; ++k)
    for (uint32_t i = 0; i < n; ++i) {
      // As estimatePaper / estimateStratified / estimateFiltered draw them (filtered: same points, other lods).
      const glm::dvec2 u =
          shading.method == DE_METHOD_PAPER ? sh::randIndependent(pixel, k, i) : sh::randStratified(pixel, k * n + i);
      out.dirs.push_back(sh::sampleKernel(f, t, u));
    }
  return out;
}

std::vector<std::vector<glm::dvec2>> coneOutline(glm::dvec3 b, double halfAngle, int points) {
  std::vector<std::vector<glm::dvec2>> lines(1);
  if (points < 2 || !(halfAngle > 0.0)) return {};
  const sh::Frame f = sh::frameFromAxis(b);
  const double s = std::sin(halfAngle), c = std::cos(halfAngle);
  for (int i = 0; i <= points; ++i) {
    const glm::dvec2 uv = sh::dirToLatLong(sh::frameToWorld(f, s, c, DE_TWO_PI * i / points));
    if (!lines.back().empty() && std::abs(uv.x - lines.back().back().x) > 0.5) lines.emplace_back();
    lines.back().push_back(uv);
  }
  return lines;
}

std::vector<uint32_t> environmentThumbnail(const Environment& env, int w, int h, const DisplaySettings& display) {
  std::vector<uint32_t> out(size_t(std::max(w, 0)) * std::max(h, 0), 0xff000000u);
  if (env.levels.empty() || w <= 0 || h <= 0) return out;
  size_t li = 0;  // the smallest level still at least w wide
  while (li + 1 < env.levels.size() && env.levels[li + 1].width >= w) ++li;
  const EnvLevel& L = env.levels[li];
  const double scale = std::exp2(double(display.exposureEv));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Box average of the level's texels under the thumbnail pixel.
      const int x0 = x * L.width / w, x1 = std::max(x0 + 1, (x + 1) * L.width / w);
      const int y0 = y * L.height / h, y1 = std::max(y0 + 1, (y + 1) * L.height / h);
      glm::dvec3 sum(0.0);
      for (int ty = y0; ty < y1; ++ty)
        for (int tx = x0; tx < x1; ++tx) {
          const float* p = &L.rgba[(size_t(ty) * L.width + tx) * 4];
          sum += glm::dvec3(p[0], p[1], p[2]);
        }
      const glm::dvec3 d = sh::displayColor(sum / double((x1 - x0) * (y1 - y0)), scale, display.tonemap);
      uint32_t c = 0xff000000u;
      for (int k = 0; k < 3; ++k) c |= uint32_t(std::lround(std::clamp(d[k], 0.0, 1.0) * 255.0)) << (8 * k);
      out[size_t(y) * w + x] = c;
    }
  return out;
}

}  // namespace diffenv
