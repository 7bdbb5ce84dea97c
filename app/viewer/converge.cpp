// converge.cpp — the running mean's standard error in display units, its quantile over the pixels, and the
// prefiltered estimator's closed form.
#include "app/viewer/converge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "renderer/core/shading.h"

namespace diffenv {

namespace {

// The change between the two means as it shows: the largest over the channels, in display units.
float displayChange(const float* a, const float* b, double scale, uint32_t tonemap) {
  if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) return 0.0f;
  const glm::dvec3 x = shading::displayColor(glm::dvec3(a[0], a[1], a[2]), scale, tonemap);
  const glm::dvec3 y = shading::displayColor(glm::dvec3(b[0], b[1], b[2]), scale, tonemap);
  const glm::dvec3 d = glm::abs(x - y);
  const double m = std::max({d.x, d.y, d.z});
  return std::isfinite(m) ? float(m) : 1.0f;
}

// The (1 - kNegligibleShare) quantile of `ratios` over `count` pixels, the others 0.
double upperQuantile(std::vector<float>& ratios, size_t count) {
  const size_t zeros = count - ratios.size();
  const size_t rank = std::min(count - 1, size_t(std::floor((1.0 - kNegligibleShare) * double(count))));
  if (rank < zeros) return 0.0;
  auto at = ratios.begin() + std::ptrdiff_t(rank - zeros);
  std::nth_element(ratios.begin(), at, ratios.end());
  return double(*at);
}

}  // namespace

ConvergenceEstimate estimateConvergence(const ImageRGBA& now, const ImageRGBA& half, uint32_t frames,
                                        const DisplaySettings& display) {
  ConvergenceEstimate e;
  const int w = now.width, h = now.height;
  if (frames < 2 || w <= 0 || h <= 0 || half.width != w || half.height != h) return e;
  const double scale = std::exp2(double(display.exposureEv));
  std::vector<float> d2(size_t(w) * h);
  for (size_t i = 0; i < d2.size(); ++i) {
    const float d = displayChange(&now.rgba[4 * i], &half.rgba[4 * i], scale, display.tonemap);
    d2[i] = d * d;
  }
  std::vector<float> ratios;  // the pixels with any change; the others count as 0
  size_t above = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double sum = 0.0;
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int sx = x + dx, sy = y + dy;
          if (sx < 0 || sy < 0 || sx >= w || sy >= h) continue;
          sum += d2[size_t(sy) * w + sx];
          ++n;
        }
      if (!(sum > 0.0)) continue;
      const float r = float(std::sqrt(sum / n) / kHalfCodeValue);
      ratios.push_back(r);
      above += r > 1.0f ? 1 : 0;
    }
  const size_t count = size_t(w) * h;
  e.above = double(above) / double(count);
  e.ratio = upperQuantile(ratios, count);
  e.converged = e.ratio <= 1.0;
  const double need = std::ceil(double(frames) * e.ratio * e.ratio);
  e.framesNeeded = e.converged ? frames : uint32_t(std::min(need, 4e9));
  return e;
}

uint32_t nextConvergenceTest(const ConvergenceEstimate& e, uint32_t frames) {
  const double want = double(e.framesNeeded) * 1.05 + 2.0;
  const double n = std::clamp(want, 2.0 * frames, 8.0 * frames);
  return uint32_t(std::min(n, 4e9)) & ~1u;
}

double prefilteredMeanError(double d, double v, double firstWeight, uint32_t samples, uint32_t frames) {
  if (frames == 0) return INFINITY;
  const double k = double(frames - 1), w = std::max(1.0, firstWeight);
  return std::sqrt(w * w * d * d + k * v / double(std::max(1u, samples))) / (w + k);
}

std::string convergenceLine(bool converged, uint32_t frames, uint32_t samples, double seconds,
                            const ConvergenceEstimate& e, bool tested) {
  char buf[160];
  const unsigned long long spp = (unsigned long long)frames * samples;
  if (converged)
    std::snprintf(buf, sizeof buf, "converged after %u frame%s (%llu spp) in %.1f s", frames, frames == 1 ? "" : "s",
                  spp, seconds);
  else if (tested)
    std::snprintf(buf, sizeof buf, "converging: %.1f %% of pixels within half a code value, ~%u frames in all",
                  100.0 * (1.0 - e.above), e.framesNeeded);
  else std::snprintf(buf, sizeof buf, "converging: first estimate after %u frames", kFirstConvergenceTest);
  return buf;
}

}  // namespace diffenv
