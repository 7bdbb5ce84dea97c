// interaction_bench_test.cpp — the benchmark's script timing, slider sweep and percentiles (the window run
// itself: tests/window/benchmark_test.sh).
#include "app/viewer/interaction_bench.h"

#include <gtest/gtest.h>

namespace diffenv {
namespace {

TEST(InteractionBench, ScriptIsTheIssuesInOrder) {
  std::vector<BenchPhase> s = benchScript(false);
  ASSERT_EQ(s.size(), 4u);
  EXPECT_STREQ(s[0].name, "orbit");
  EXPECT_EQ(s[0].seconds, 5.0);
  EXPECT_STREQ(s[1].name, "slider");
  EXPECT_EQ(s[1].seconds, 4.0);
  EXPECT_STREQ(s[2].name, "still");
  EXPECT_EQ(s[2].seconds, 3.0);
  EXPECT_STREQ(s[3].name, "checker");
  EXPECT_EQ(s[3].seconds, 2.0);
  EXPECT_NEAR(benchScript(true)[1].seconds, 0.8, 1e-12);
  EXPECT_EQ(benchAdvance(s, 0, 4.999, 100, 1), 0u);
  EXPECT_EQ(benchAdvance(s, 0, 5.0, 1, 1), 1u);
  EXPECT_EQ(benchAdvance(s, 0, 5.0, 0, 1), 0u) << "every phase shows at least one frame";
  EXPECT_EQ(benchAdvance(s, 2, 9.0, 2, 3), 2u) << "--quick: three";
  EXPECT_EQ(benchAdvance(s, 3, 2.0, 3, 3), 4u);
  EXPECT_EQ(benchAdvance(s, 4, 100.0, 100, 1), 4u) << "done stays done";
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

}  // namespace
}  // namespace diffenv
