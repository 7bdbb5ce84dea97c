// budget_test.cpp — the frame-budget controller against simulated machines: it settles below the target,
// does not oscillate, follows a machine that slows down, keeps pinned estimators and hands back the
// user's settings when still.
#include "app/viewer/budget.h"

#include <cmath>

#include <gtest/gtest.h>

namespace diffenv {
namespace {

constexpr double kFullMp = 1280.0 * 720.0 / 1e6;

// A machine whose render cost has its own shape (not the controller's): ms = speed x (pixels x
// (1 + w x samples) + c) for each estimator, plus a fixed rest of the frame.
struct Machine {
  double speed = 14.0;  // ms per megapixel of fixed work
  double w[DE_METHOD_COUNT] = {0.09, 0.15, 0.25, 0.0};
  double constantMp = 0.15;
  double otherMs = 6.0;
  double renderMs(const RenderChoice& c) const {
    double mp = kFullMp * c.scale * c.scale;
    return speed * (mp * (1.0 + w[c.method] * c.samples) + constantMp);
  }
};

struct SimRun {
  std::vector<RenderChoice> choices;
  std::vector<double> intervals;
};

SimRun simulate(BudgetController& c, const Machine& m, const FrameBudget& b, const ShadingSettings& user, int frames,
                bool ready = false) {
  SimRun run;
  for (int i = 0; i < frames; ++i) {
    RenderChoice ch = budgetChoose(c, b, user, true, kFullMp, ready);
    double render = m.renderMs(ch), interval = render + m.otherMs;
    budgetObserve(c, ch, kFullMp * ch.scale * ch.scale, render, interval);
    run.choices.push_back(ch);
    run.intervals.push_back(interval);
  }
  return run;
}

int changes(const SimRun& r, size_t from) {
  int n = 0;
  for (size_t i = from + 1; i < r.choices.size(); ++i) n += !(r.choices[i] == r.choices[i - 1]);
  return n;
}

TEST(FrameBudget, LadderIsCheapestFirstAndRespectsTheSampleCap) {
  for (uint32_t m = 0; m < DE_METHOD_COUNT; ++m)
    for (uint32_t cap : {1u, 4u, 16u, 64u}) {
      std::vector<Rung> l = qualityLadder(m, cap);
      ASSERT_FALSE(l.empty());
      EXPECT_EQ(l.back().scale, 1.0f) << "the top rung is full size";
      for (size_t i = 1; i < l.size(); ++i) {
        EXPECT_GT(renderWork(m, l[i].samples, l[i].scale * l[i].scale),
                  renderWork(m, l[i - 1].samples, l[i - 1].scale * l[i - 1].scale))
            << "method " << m << " cap " << cap << " rung " << i;
        EXPECT_LE(l[i].samples, std::max(cap, 1u));
      }
    }
}

TEST(FrameBudget, PrefilteredClimbsInFineStepsAboveHalfSize) {
  // A moving prefiltered frame's sharpness is its resolution: a coarse step would leave much of the
  // target unspent (0.7 -> 0.85 is 47 % more pixels).
  const std::vector<Rung> l = qualityLadder(DE_METHOD_PREFILTERED, 16);
  for (size_t i = 1; i < l.size(); ++i) {
    EXPECT_EQ(l[i].samples, 1u);
    if (l[i - 1].scale >= 0.5f) EXPECT_LE(l[i].scale - l[i - 1].scale, 0.1f + 1e-6f) << i;
  }
}

TEST(FrameBudget, StillOrOffGivesTheUsersSettingsAtFullSize) {
  BudgetController c;
  FrameBudget b;
  ShadingSettings user;
  user.method = DE_METHOD_STRATIFIED;
  user.samples = 32;
  RenderChoice still = budgetChoose(c, b, user, false, kFullMp, true);
  EXPECT_EQ(still, (RenderChoice{1.0f, DE_METHOD_STRATIFIED, 32, false}));
  b.enabled = false;
  EXPECT_EQ(budgetChoose(c, b, user, true, kFullMp, true), still);
}

TEST(FrameBudget, FirstMovingFrameWithoutMeasurementsIsTheCheapest) {
  BudgetController c;
  RenderChoice ch = budgetChoose(c, FrameBudget{}, ShadingSettings{}, true, kFullMp, false);
  EXPECT_TRUE(ch.interactive);
  EXPECT_EQ(ch.method, uint32_t(DE_METHOD_FILTERED));
  EXPECT_EQ(ch.scale, qualityLadder(DE_METHOD_FILTERED, 16).front().scale);
}

TEST(FrameBudget, SettlesBelowTheTargetWithoutOscillating) {
  for (double speed : {4.0, 14.0, 40.0}) {
    BudgetController c;
    Machine m;
    m.speed = speed;
    FrameBudget b;
    SimRun r = simulate(c, m, b, ShadingSettings{}, 80);
    double last = r.intervals.back();
    EXPECT_LE(last, b.targetMs) << "speed " << speed;
    EXPECT_LE(changes(r, 40), 1) << "speed " << speed << ": the choice keeps changing";
    // Not needlessly low: the next rung up would not fit (or it is the top rung).
    std::vector<Rung> l = qualityLadder(DE_METHOD_FILTERED, 16);
    const RenderChoice& ch = r.choices.back();
    size_t i = 0;
    while (i < l.size() && !(l[i].scale == ch.scale && l[i].samples == ch.samples)) ++i;
    ASSERT_LT(i, l.size());
    if (i + 1 < l.size() && speed < 40.0) {
      RenderChoice up{l[i + 1].scale, ch.method, l[i + 1].samples, true};
      EXPECT_GT(m.renderMs(up) + m.otherMs, 0.8 * b.targetMs * 0.8) << "speed " << speed << ": stopped far below";
    }
  }
}

TEST(FrameBudget, FollowsAMachineThatSlowsDownWithinAFewFrames) {
  BudgetController c;
  Machine m;
  FrameBudget b;
  simulate(c, m, b, ShadingSettings{}, 40);
  m.speed *= 3.0;  // other work started on the same cores
  SimRun r = simulate(c, m, b, ShadingSettings{}, 12);
  EXPECT_LE(r.intervals.back(), b.targetMs);
  int over = 0;
  for (double v : r.intervals) over += v > b.targetMs;
  EXPECT_LE(over, 4) << "took too long to step down";
}

TEST(FrameBudget, OneSlowFrameDoesNotThrowItToTheBottom) {
  BudgetController c;
  Machine m;
  FrameBudget b;
  SimRun before = simulate(c, m, b, ShadingSettings{}, 40);
  RenderChoice settled = before.choices.back();
  RenderChoice ch = budgetChoose(c, b, ShadingSettings{}, true, kFullMp, false);
  budgetObserve(c, ch, kFullMp * ch.scale * ch.scale, 400.0, 410.0);  // a shader compiled on first use
  SimRun after = simulate(c, m, b, ShadingSettings{}, 10);
  EXPECT_EQ(after.choices.back(), settled);
  EXPECT_GT(after.choices[1].scale, qualityLadder(DE_METHOD_FILTERED, 16).front().scale);
}

TEST(FrameBudget, PrefilteredOnceReadyUnlessPinned) {
  BudgetController c;
  ShadingSettings user;  // paper, 16 spp
  EXPECT_EQ(budgetChoose(c, FrameBudget{}, user, true, kFullMp, true).method, uint32_t(DE_METHOD_PREFILTERED));
  EXPECT_EQ(budgetChoose(c, FrameBudget{}, user, true, kFullMp, false).method, uint32_t(DE_METHOD_FILTERED));
  FrameBudget pinned;
  pinned.pinEstimator = true;
  SimRun r = simulate(c, Machine{}, pinned, user, 30, true);
  for (const RenderChoice& ch : r.choices) {
    EXPECT_EQ(ch.method, uint32_t(DE_METHOD_PAPER));
    EXPECT_LE(ch.samples, 16u);
  }
  EXPECT_LE(r.intervals.back(), pinned.targetMs);
}

TEST(FrameBudget, AFastMachineReachesFullSize) {
  BudgetController c;
  Machine m;
  m.speed = 1.0;
  m.otherMs = 1.0;
  SimRun r = simulate(c, m, FrameBudget{}, ShadingSettings{}, 30, true);
  EXPECT_EQ(r.choices.back().scale, 1.0f);
}

TEST(FrameBudget, ATooSlowMachineStaysOnTheCheapestRung) {
  BudgetController c;
  Machine m;
  m.speed = 400.0;
  SimRun r = simulate(c, m, FrameBudget{}, ShadingSettings{}, 30);
  EXPECT_EQ(r.choices.back().scale, qualityLadder(DE_METHOD_FILTERED, 16).front().scale);
  EXPECT_EQ(r.choices.back().samples, 1u);
}

TEST(FrameBudget, PredictionNeedsAMeasurement) {
  BudgetController c;
  RenderChoice ch{0.5f, DE_METHOD_FILTERED, 2, true};
  EXPECT_LT(budgetPredictMs(c, ch, kFullMp), 0.0);
  budgetObserve(c, RenderChoice{1.0f, DE_METHOD_PAPER, 16, false}, kFullMp, 36.0, 45.0);
  double p = budgetPredictMs(c, ch, kFullMp);
  EXPECT_GT(p, 9.0);  // the rest of the frame alone
  EXPECT_LT(p, 45.0);
}

}  // namespace
}  // namespace diffenv
