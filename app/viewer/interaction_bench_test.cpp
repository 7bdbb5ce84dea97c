// interaction_bench_test.cpp — the benchmark's script timing, slider sweep and percentiles (the window run
// itself: tests/window/benchmark_test.sh).
#include "app/viewer/interaction_bench.h"

#include <cmath>

#include <gtest/gtest.h>

namespace diffenv {
namespace {

TEST(InteractionBench, ScriptIsTheIssuesInOrder) {
  std::vector<BenchPhase> s = benchScript(false);
  ASSERT_EQ(s.size(), 6u);
  EXPECT_STREQ(s[0].name, "orbit");
  EXPECT_EQ(s[0].seconds, 5.0);
  EXPECT_STREQ(s[1].name, "slider");
  EXPECT_EQ(s[1].seconds, 4.0);
  EXPECT_STREQ(s[2].name, "still");
  EXPECT_EQ(s[2].seconds, 3.0);
  EXPECT_STREQ(s[3].name, "checker");
  EXPECT_EQ(s[3].seconds, 2.0);
  EXPECT_STREQ(s[4].name, "grab");
  EXPECT_EQ(s[4].seconds, 10.0) << "four times 2 s still and a drag of 0.5 s";
  EXPECT_STREQ(s[5].name, "rest");
  EXPECT_EQ(s[5].seconds, 5.0) << "measured after converging";
  EXPECT_NEAR(benchScript(true)[1].seconds, 0.8, 1e-12);
  EXPECT_EQ(benchAdvance(s, 0, 4.999, 100, 1), 0u);
  EXPECT_EQ(benchAdvance(s, 0, 5.0, 1, 1), 1u);
  EXPECT_EQ(benchAdvance(s, 0, 5.0, 0, 1), 0u) << "every phase shows at least one frame";
  EXPECT_EQ(benchAdvance(s, 2, 9.0, 2, 3), 2u) << "--quick: three";
  EXPECT_EQ(benchAdvance(s, 3, 2.0, 3, 3), 4u);
  EXPECT_EQ(benchAdvance(s, 6, 100.0, 100, 1), 6u) << "done stays done";
}

TEST(InteractionBench, SliderSweepsUpAndBack) {
  EXPECT_EQ(sliderSweep(0.0, 4.0), 0.0f);
  EXPECT_FLOAT_EQ(sliderSweep(1.0, 4.0), 0.5f);
  EXPECT_EQ(sliderSweep(2.0, 4.0), 1.0f);
  EXPECT_FLOAT_EQ(sliderSweep(3.0, 4.0), 0.5f);
  EXPECT_EQ(sliderSweep(4.0, 4.0), 0.0f);
  EXPECT_EQ(sliderSweep(9.0, 4.0), 0.0f);
  EXPECT_EQ(sliderSweep(1.0, 0.0), 0.0f);
}

TEST(InteractionBench, NearestRankPercentile) {
  EXPECT_EQ(percentile({}, 50.0), 0.0);
  EXPECT_EQ(percentile({7.0}, 95.0), 7.0);
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(double(i));
  EXPECT_EQ(percentile(v, 50.0), 50.0);
  EXPECT_EQ(percentile(v, 95.0), 95.0);
  EXPECT_EQ(percentile(v, 100.0), 100.0);
  EXPECT_EQ(percentile(v, 0.0), 1.0);
}

TEST(InteractionBench, PsnrOfEightBitImages) {
  const uint8_t a[6] = {10, 20, 30, 40, 50, 60};
  uint8_t b[6] = {10, 20, 30, 40, 50, 60};
  EXPECT_TRUE(std::isinf(psnr8(a, b, 6)));
  b[0] = 11;  // MSE 1/6
  EXPECT_NEAR(psnr8(a, b, 6), 10.0 * std::log10(255.0 * 255.0 * 6.0), 1e-9);
}

}  // namespace
}  // namespace diffenv
