// budget.h — the frame-budget controller: what to draw next so that a moving view keeps its frame rate.
//
// While anything moves (camera, slider, checker, a new model or environment) the controller picks the
// render scale, the samples per pixel and, unless the user pinned one, the estimator (prefiltered once
// its levels are built, filtered until then) so that frames come at the target interval. It predicts a
// choice's cost from the measured times of the last frames: the renderer's GPU time per unit of work
// (pixels and samples) of each estimator, and the rest of the frame (tone map, panel, present, the
// window system) measured as interval minus render. When the view is still it hands back the user's
// own estimator and samples at full size, and the running mean refines that until it converges.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "app/cli/settings.h"
#include "renderer/core/settings.h"

namespace diffenv {

// FrameBudget, the panel's and the settings file's part of it, and kMinTargetMs, kMaxTargetMs: app/cli/settings.h.

// What the next frame draws.
struct RenderChoice {
  float scale = 1.0f;  // of the window's width and height
  uint32_t method = DE_METHOD_PAPER;
  uint32_t samples = 16;
  bool interactive = false;  // the controller's pick for a moving view; false: the user's settings

  bool operator==(const RenderChoice&) const = default;
};

// One rung of the quality ladder: cheapest first. Sampling estimators climb in scale and samples;
// prefiltered (one lookup pair per pixel) in scale only.
struct Rung {
  float scale;
  uint32_t samples;
};
std::vector<Rung> qualityLadder(uint32_t method, uint32_t maxSamples);

// Relative work of drawing `method` with `samples` at `megapixels`: pixels x (1 + w x samples) + a
// per-frame constant (geometry, passes). w, the cost of one more sample relative to a pixel's fixed
// work, and the constant are the shape measured by `diffenv bench` (docs/performance.md); they are only
// used to compare two choices, the absolute cost always comes from measured frames.
double renderWork(uint32_t method, uint32_t samples, double megapixels);

// The last few measurements of one quantity; its estimate is their median, so that one hiccup (a
// shader compiled on first use, another process) is ignored and a lasting change is followed after
// two frames.
struct RecentSamples {
  std::array<double, 3> v{};
  uint32_t count = 0, next = 0;
  void push(double x);
  double estimate() const;  // < 0: none yet
};

struct BudgetController {
  std::array<RecentSamples, DE_METHOD_COUNT> msPerWork{};  // measured GPU ms per renderWork, per estimator
  RecentSamples otherMs;                                    // measured interval - render
  bool haveChoice = false;
  RenderChoice last;  // the last interactive choice (the ladder climbs from it)
};

// A measured frame: what it drew, at how many pixels, its renderer GPU time and (when known, > 0) the
// interval since the frame before it. Refining frames count too: they measure the user's estimator.
void budgetObserve(BudgetController& c, const RenderChoice& drawn, double megapixels, double renderMs,
                   double intervalMs);

// The next frame's choice. `moving`: the view changed within the hold time. `fullMegapixels`: the
// window's size. `prefilteredReady`: every pyramid level the current shading needs is built.
RenderChoice budgetChoose(BudgetController& c, const FrameBudget& b, const ShadingSettings& user, bool moving,
                          double fullMegapixels, bool prefilteredReady);

// The predicted interval in ms of a choice (the measured cost model), or < 0 where nothing is measured yet.
double budgetPredictMs(const BudgetController& c, const RenderChoice& choice, double fullMegapixels);

// How long a change counts as motion: the gap between two events of one drag on a slow frame.
inline constexpr double kMotionHoldS = 0.25;

}  // namespace diffenv
