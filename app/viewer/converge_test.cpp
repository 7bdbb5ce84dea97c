// converge_test.cpp — the still view's convergence test on synthetic running means.
#include "app/viewer/converge.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace diffenv {
namespace {

// The running means after n / 2 and n frames of grey g with per-frame noise sigma, drawn per pixel.
struct Means {
  ImageRGBA half, now;
};
Means means(int w, int h, float g, double sigma, uint32_t n, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Means m;
  for (ImageRGBA* i : {&m.half, &m.now}) {
    i->width = w;
    i->height = h;
    i->rgba.assign(size_t(w) * h * 4, 1.0f);
  }
  for (size_t p = 0; p < size_t(w) * h; ++p) {
    // Each half's mean has standard deviation sigma / sqrt(n / 2).
    const double first = g + noise(rng) / std::sqrt(n / 2.0), second = g + noise(rng) / std::sqrt(n / 2.0);
    for (int c = 0; c < 3; ++c) {
      m.half.rgba[4 * p + c] = float(first);
      m.now.rgba[4 * p + c] = float(0.5 * (first + second));
    }
  }
  return m;
}

TEST(Convergence, StandardErrorAgainstHalfACodeValue) {
  const DisplaySettings d;
  // A noiseless image (a mirror, the background) has converged.
  Means still = means(32, 16, 0.3f, 0.0, 16);
  EXPECT_TRUE(estimateConvergence(still.now, still.half, 16, d).converged);
  // Frames of standard deviation 0.1 at a mid grey: far from converged after 16 frames; the predicted
  // count is about where the standard error (0.1 / sqrt(N) times the curve's slope) is half a code value.
  Means m = means(64, 64, 0.3f, 0.1, 16);
  const ConvergenceEstimate e = estimateConvergence(m.now, m.half, 16, d);
  EXPECT_FALSE(e.converged);
  EXPECT_GT(e.above, 0.99);
  EXPECT_GT(e.framesNeeded, 1000u);
  Means there = means(64, 64, 0.3f, 0.1, e.framesNeeded);
  const ConvergenceEstimate again = estimateConvergence(there.now, there.half, e.framesNeeded, d);
  EXPECT_LT(again.ratio, 1.3) << "predicted " << e.framesNeeded;
  EXPECT_GT(again.ratio, 0.6) << "predicted " << e.framesNeeded;
  Means beyond = means(64, 64, 0.3f, 0.1, e.framesNeeded * 3);
  EXPECT_TRUE(estimateConvergence(beyond.now, beyond.half, e.framesNeeded * 3, d).converged);
  // The same noise six stops brighter, where the tone curve flattens, shows less: fewer frames.
  DisplaySettings bright;
  bright.exposureEv = 6.0f;
  EXPECT_LT(estimateConvergence(m.now, m.half, 16, bright).framesNeeded, e.framesNeeded / 4);
}

TEST(Convergence, ANegligibleShareOfPixelsMayStayNoisy) {
  const DisplaySettings d;
  Means m = means(200, 100, 0.3f, 0.0, 64);
  auto firefly = [&](int i) {  // a pixel that changed by a lot, far from the others
    const int x = 5 + (i * 17) % 190, y = 5 + 7 * (i / 11);
    m.now.rgba[(size_t(y) * 200 + x) * 4 + 1] += 0.5f;
  };
  for (int i = 0; i < 2; ++i) firefly(i);  // with their 3x3 neighbourhoods, 0.09 % of the pixels
  EXPECT_TRUE(estimateConvergence(m.now, m.half, 64, d).converged);
  for (int i = 2; i < 40; ++i) firefly(i);  // 1.8 %
  const ConvergenceEstimate e = estimateConvergence(m.now, m.half, 64, d);
  EXPECT_FALSE(e.converged);
  EXPECT_NEAR(e.above, 40 * 9 / 20000.0, 2e-3);
}

TEST(Convergence, NextTestFollowsThePredictionWithinLimits) {
  ConvergenceEstimate e;
  e.framesNeeded = 100;
  EXPECT_EQ(nextConvergenceTest(e, 16), 106u);
  e.framesNeeded = 1000000;
  EXPECT_EQ(nextConvergenceTest(e, 16), 128u);  // an estimate from 16 frames is not trusted that far
  e.framesNeeded = 3;
  EXPECT_EQ(nextConvergenceTest(e, 16), 32u);
}

TEST(Convergence, PrefilteredClosedForm) {
  // The first frame alone: its own error; corrected frames pull the mean towards the truth as 1 / sqrt(k).
  EXPECT_DOUBLE_EQ(prefilteredMeanError(0.004, 1e-2, 100.0, 16, 1), 0.004);
  EXPECT_LT(prefilteredMeanError(0.004, 1e-2, 100.0, 16, 1000), 0.004);
  EXPECT_NEAR(prefilteredMeanError(0.0, 1.6e-1, 1.0, 16, 1000001), std::sqrt(1e-2 * 1e6) / 1e6, 1e-9);
}

}  // namespace
}  // namespace diffenv
