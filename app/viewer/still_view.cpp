// still_view.cpp — the convergence test's readbacks and schedule, and the still frame's bands.
#include "app/viewer/still_view.h"

#include <algorithm>
#include <cmath>

#include "renderer/gpu/renderer.h"

namespace diffenv {

namespace {

void converge(StillView& v, uint32_t frames, double now) {
  v.converged = true;
  v.frames = frames;
  v.seconds = now - v.startedAt;
}

// The prefiltered first frame: converged at once when the build's estimate of its error is already below
// half a code value (exact levels, no split view: their estimates are the frame's).
bool prefilteredFirstFrame(StillView& v, const Renderer& r, uint32_t samples, double now) {
  if (r.accumulated != 1 || r.method != DE_METHOD_PREFILTERED || !r.pyramidExact || r.splitAt >= 0.0f) return false;
  double rms = 0.0, variance = 0.0;
  if (!prefilteredErrorEstimate(r, rms, variance)) return false;
  if (prefilteredMeanError(rms, variance, r.pyramidFrameWeight, samples, 1) > kHalfCodeValue) return false;
  converge(v, 1, now);
  return true;
}

void judge(StillView& v, uint32_t frames, const DisplaySettings& display, double now) {
  v.estimate = estimateConvergence(v.last, v.snapshot, frames, display);
  v.tested = true;
  v.display = display;
  if (v.estimate.converged) converge(v, frames, now);
  else v.nextTest = nextConvergenceTest(v.estimate, frames);
}

}  // namespace

void restartStillView(StillView& v, double now) {
  v = StillView{};
  v.startedAt = now;
}

void updateStillView(StillView& v, Renderer& r, const DisplaySettings& display, uint32_t samples, double now) {
  const uint32_t n = r.accumulated;
  if (v.converged && display != v.display && v.tested) {  // brighter may show what darker hid: judge again
    v.converged = false;
    judge(v, v.frames, display, now);
    if (!v.converged) v.snapshot = ImageRGBA{}, v.nextTest = std::max(v.nextTest, 2 * n);
    return;
  }
  if (v.converged || n == 0 || prefilteredFirstFrame(v, r, samples, now)) return;
  if (n < v.nextTest / 2) return;
  if (v.snapshot.rgba.empty()) {
    if (n == v.nextTest / 2) v.snapshot = readbackTarget(r);
    else v.nextTest = 2 * n;  // past its half without a snapshot (the loop missed it): from here
    return;
  }
  if (n < v.nextTest) return;
  v.last = readbackTarget(r);
  judge(v, n, display, now);
  if (!v.converged) v.snapshot = ImageRGBA{};
}

uint32_t stillBandEnd(double msPerRow, double targetMs, uint32_t from, uint32_t height) {
  if (from >= height) return height;
  const uint32_t least = std::max(1u, (height + kMaxBands - 1) / kMaxBands);
  uint32_t rows = least;  // nothing measured: a probe
  if (msPerRow > 0.0 && std::isfinite(msPerRow)) {
    const double fit = std::floor(kBandShare * std::max(1.0, targetMs) / msPerRow);
    rows = uint32_t(std::clamp(fit, double(least), double(height)));
  }
  return from + std::min(rows, height - from);
}

BandPlan nextBand(uint32_t row, bool restart, bool whole, double msPerRow, double targetMs, uint32_t height) {
  if (restart || row >= height) row = 0;
  if (whole) return BandPlan{0, height, true};
  const uint32_t end = stillBandEnd(msPerRow, targetMs, row, height);
  return BandPlan{row, end, end >= height};
}

}  // namespace diffenv
