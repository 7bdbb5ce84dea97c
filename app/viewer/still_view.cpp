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

void measureBand(RowCosts& c, uint32_t height, uint32_t begin, uint32_t end, double gpuMs) {
  if (c.ms.size() != height) c = RowCosts{std::vector<float>(height, 0.0f), 0};
  end = std::min(end, height);
  if (begin >= end || !(gpuMs > 0.0) || !std::isfinite(gpuMs)) return;
  const float perRow = float(gpuMs / double(end - begin));
  for (uint32_t r = begin; r < end; ++r) c.ms[r] = std::max(perRow, c.ms[r] * kRowCostDecay);
  c.lastRows = end - begin;
}

uint32_t stillBandEnd(const RowCosts& c, double targetMs, uint32_t from, uint32_t height) {
  if (from >= height) return height;
  const uint32_t least = std::max(1u, (height + kMaxBands - 1) / kMaxBands);
  const float dearest = c.ms.size() == height ? *std::max_element(c.ms.begin(), c.ms.end()) : 0.0f;
  if (!(dearest > 0.0f)) return from + std::min(least, height - from);  // nothing measured: a probe
  const double budget = kBandShare * std::max(1.0, targetMs);
  const uint32_t unmeasuredRows = std::max(least, 2 * c.lastRows);
  double sum = 0.0;
  uint32_t unmeasured = 0, r = from;
  for (; r < height; ++r) {
    const uint32_t lo = r > least ? r - least : 0, hi = std::min(height, r + least + 1);
    float cost = *std::max_element(c.ms.begin() + lo, c.ms.begin() + hi);
    if (cost <= 0.0f) cost = dearest, ++unmeasured;
    // (1 + 1e-6: the float figures of a frame that fits exactly must not lose its last row to rounding)
    if (r - from >= least && (sum + cost > budget * (1.0 + 1e-6) || unmeasured > unmeasuredRows)) break;
    sum += cost;
  }
  return r;
}

BandPlan nextBand(uint32_t row, bool restart, bool whole, const RowCosts& c, double targetMs, uint32_t height) {
  if (restart || row >= height) row = 0;
  if (whole) return BandPlan{0, height, true};
  const uint32_t end = stillBandEnd(c, targetMs, row, height);
  return BandPlan{row, end, end >= height};
}

}  // namespace diffenv
