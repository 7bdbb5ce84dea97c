// budget.cpp — the quality ladder, the measured cost model (medians of the last frames) and the choice with hysteresis.
#include "app/viewer/budget.h"

#include <algorithm>
#include <cmath>

namespace diffenv {

namespace {

// The cost of one more sample per pixel relative to a pixel's fixed work (depth prepass, background,
// shading setup), from docs/performance.md's 1280x720 frame times: paper 16 spp 36.2 ms, stratified
// 16 spp 62.1 ms, filtered 16 spp 68.3 ms against 16.5 ms for one prefiltered lookup pair.
constexpr std::array<double, DE_METHOD_COUNT> kSampleWeight = {0.075, 0.17, 0.2, 0.0};
// The per-frame work that does not scale with pixels, in megapixels of fixed work (640x360 costs
// 2.6x less than 1280x720, not 4x).
constexpr double kFrameConstantMp = 0.2;
// Aim: climb only when the prediction is below kClimb x target, step down once it is above kDrop x
// target, to the highest rung below kAim x target. The gap keeps two neighbouring rungs from taking
// turns (each change of scale reallocates the render target).
constexpr double kClimb = 0.8, kAim = 0.9, kDrop = 1.0;
constexpr size_t kMaxClimb = 2;  // rungs per frame upwards; downwards at once

uint32_t clampMethod(uint32_t m) { return std::min(m, uint32_t(DE_METHOD_COUNT - 1)); }

// ms per unit of work for `method`: its own measurement, else the most expensive one measured for
// another estimator (work already accounts for the estimators' difference); 0 when nothing is known.
double perWork(const BudgetController& c, uint32_t method) {
  const double own = c.msPerWork[method].estimate();
  if (own > 0.0) return own;
  double best = 0.0;
  for (const RecentSamples& r : c.msPerWork) best = std::max(best, r.estimate());
  return best;
}

}  // namespace

void RecentSamples::push(double x) {
  if (!std::isfinite(x) || x < 0.0) return;
  v[next] = x;
  next = (next + 1) % uint32_t(v.size());
  count = std::min(count + 1, uint32_t(v.size()));
}

double RecentSamples::estimate() const {
  if (count == 0) return -1.0;
  if (count == 1) return v[0];
  if (count == 2) return std::min(v[0], v[1]);  // a first frame is often slow (pipelines compiled on first use)
  std::array<double, 3> s = v;
  std::sort(s.begin(), s.end());
  return s[1];
}

std::vector<Rung> qualityLadder(uint32_t method, uint32_t maxSamples) {
  // Prefiltered spends the whole budget on resolution, so its rungs are fine above half size (where the
  // sharpness is decided: 640x360 38 dB, 960x540 41 dB stretched at 1280x720, issue 17): no rung wastes
  // more than ~12 % of the pixels the target leaves.
  static constexpr float kScales[] = {0.25f, 0.35f, 0.5f, 0.6f, 0.7f, 0.75f, 0.8f, 0.85f, 0.9f, 1.0f};
  static constexpr Rung kSampling[] = {{0.25f, 1}, {0.35f, 1}, {0.5f, 1}, {0.5f, 2}, {0.6f, 2}, {0.7f, 2},
                                       {0.7f, 4},  {0.85f, 4}, {1.0f, 4}, {1.0f, 8}, {1.0f, 16}};
  std::vector<Rung> out;
  if (clampMethod(method) == DE_METHOD_PREFILTERED) {
    for (float s : kScales) out.push_back({s, 1});
    return out;
  }
  const uint32_t cap = std::max(1u, maxSamples);
  for (Rung r : kSampling) {
    r.samples = std::min(r.samples, cap);
    if (out.empty() || out.back().scale != r.scale || out.back().samples != r.samples) out.push_back(r);
  }
  return out;
}

double renderWork(uint32_t method, uint32_t samples, double megapixels) {
  return std::max(0.0, megapixels) * (1.0 + kSampleWeight[clampMethod(method)] * double(std::max(1u, samples))) +
         kFrameConstantMp;
}

void budgetObserve(BudgetController& c, const RenderChoice& drawn, double megapixels, double renderMs,
                   double intervalMs) {
  if (!(renderMs > 0.0) || !(megapixels > 0.0)) return;
  const uint32_t m = clampMethod(drawn.method);
  c.msPerWork[m].push(renderMs / renderWork(m, drawn.samples, megapixels));
  if (intervalMs > 0.0) c.otherMs.push(std::max(0.0, intervalMs - renderMs));
}

double budgetPredictRenderMs(const BudgetController& c, const RenderChoice& choice, double fullMegapixels) {
  const uint32_t m = clampMethod(choice.method);
  const double k = perWork(c, m);
  if (k <= 0.0) return -1.0;
  const double mp = fullMegapixels * double(choice.scale) * double(choice.scale);
  return k * renderWork(m, choice.samples, mp);
}

double budgetPredictMs(const BudgetController& c, const RenderChoice& choice, double fullMegapixels) {
  const double render = budgetPredictRenderMs(c, choice, fullMegapixels);
  return render < 0.0 ? -1.0 : render + std::max(0.0, c.otherMs.estimate());
}

RenderChoice budgetChoose(BudgetController& c, const FrameBudget& b, const ShadingSettings& user, bool moving,
                          double fullMegapixels, bool prefilteredReady) {
  RenderChoice still{1.0f, clampMethod(user.method), std::max(1u, user.samples), false};
  if (!b.enabled || !moving) return still;
  const uint32_t method = b.pinEstimator
                              ? still.method
                              : (prefilteredReady ? uint32_t(DE_METHOD_PREFILTERED) : uint32_t(DE_METHOD_FILTERED));
  const std::vector<Rung> ladder = qualityLadder(method, still.samples);
  auto choiceAt = [&](size_t i) { return RenderChoice{ladder[i].scale, method, ladder[i].samples, true}; };
  auto predict = [&](size_t i) { return budgetPredictMs(c, choiceAt(i), fullMegapixels); };
  const double target = std::clamp(double(b.targetMs), double(kMinTargetMs), double(kMaxTargetMs));

  // Where the ladder stands now: the last interactive choice, when it was on this ladder.
  size_t current = ladder.size();
  if (c.haveChoice && c.last.method == method)
    for (size_t i = 0; i < ladder.size(); ++i)
      if (ladder[i].scale == c.last.scale && ladder[i].samples == c.last.samples) current = i;

  auto highestBelow = [&](double limit) {
    size_t best = 0;
    for (size_t i = 0; i < ladder.size(); ++i) {
      double p = predict(i);
      if (p >= 0.0 && p <= limit) best = i;
    }
    return best;
  };
  size_t next;
  if (current == ladder.size()) {
    next = highestBelow(kAim * target);  // nothing measured yet: rung 0, measured by the next frame
  } else {
    const double now = predict(current);
    if (now > kDrop * target) next = std::min(current, highestBelow(kAim * target));
    else next = std::max(current, std::min(highestBelow(kClimb * target), current + kMaxClimb));
  }
  c.last = choiceAt(next);
  c.haveChoice = true;
  return c.last;
}

}  // namespace diffenv
