// compare_test.cpp — the golden-image verdicts (ok:/FAIL: lines against thresholds) and the error heat map.
#include "app/cli/compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace diffenv {
namespace {

CompareResult result(double psnr, double rmse) {
  CompareResult r;
  r.psnrDisplay = psnr;
  r.rmseLinear = rmse;
  return r;
}

TEST(Compare, VerdictPassesAtAndAboveTheThreshold) {
  CompareVerdict v = judgeComparison(result(40.0, 0.01), {40.0, std::nullopt}, "a.png", "b.png");
  EXPECT_TRUE(v.pass);
  EXPECT_EQ(v.line, "ok: a.png vs b.png: psnr=40.00 dB (>= 40), rmse=0.01");
  v = judgeComparison(result(std::numeric_limits<double>::infinity(), 0.0), {40.0, 0.0}, "a", "b");
  EXPECT_TRUE(v.pass) << v.line;
  EXPECT_EQ(v.line, "ok: a vs b: psnr=inf dB (>= 40), rmse=0 (<= 0)");
}

TEST(Compare, VerdictFailsNamingTheFigureAndTheThreshold) {
  CompareVerdict v = judgeComparison(result(39.99, 0.01), {40.0, std::nullopt}, "shot.png", "golden.png");
  EXPECT_FALSE(v.pass);
  EXPECT_EQ(v.line, "FAIL: shot.png vs golden.png: psnr=39.99 dB is below --min-psnr 40");
  v = judgeComparison(result(50.0, 0.2), {40.0, 0.1}, "a", "b");
  EXPECT_FALSE(v.pass);
  EXPECT_EQ(v.line, "FAIL: a vs b: rmse=0.2 is above --max-rmse 0.1");
  v = judgeComparison(result(30.0, 0.2), {40.0, 0.1}, "a", "b");
  EXPECT_EQ(v.line, "FAIL: a vs b: psnr=30.00 dB is below --min-psnr 40; rmse=0.2 is above --max-rmse 0.1");
  // A NaN figure never passes.
  v = judgeComparison(result(std::nan(""), 0.0), {10.0, std::nullopt}, "a", "b");
  EXPECT_FALSE(v.pass);
}

TEST(Compare, CoverageFiguresBesideTheWholeImages) {
  CompareResult r = result(40.61, 0.01);
  EXPECT_EQ(coverageFields(r), "");  // not both with alpha
  r.coverageDiffers = 0;
  EXPECT_EQ(coverageFields(r), "");  // covered alike: nothing to add
  EXPECT_EQ(judgeComparison(r, {40.0, std::nullopt}, "a", "b").line, "ok: a vs b: psnr=40.61 dB (>= 40), rmse=0.01");
  r.coverageDiffers = 2;
  r.psnrSameCoverage = 47.034;
  EXPECT_EQ(coverageFields(r), " coverage_differs=2 psnr_same_coverage=47.03");
  // The names hold no "psnr=": scripts that take the last psnr= on the line still read the whole image's.
  EXPECT_EQ(coverageFields(r).find("psnr="), std::string::npos);
  CompareVerdict v = judgeComparison(r, {40.0, std::nullopt}, "a", "b");
  EXPECT_EQ(v.line, "ok: a vs b: psnr=40.61 dB (>= 40), rmse=0.01, coverage_differs=2 psnr_same_coverage=47.03");
  v = judgeComparison(r, {45.0, std::nullopt}, "a", "b");
  EXPECT_EQ(v.line, "FAIL: a vs b: psnr=40.61 dB is below --min-psnr 45; coverage_differs=2 psnr_same_coverage=47.03");
  r.psnrSameCoverage = std::numeric_limits<double>::infinity();
  EXPECT_EQ(coverageFields(r), " coverage_differs=2 psnr_same_coverage=inf");
}

TEST(Compare, InfernoEndsAndMonotoneLightness) {
  float lo[3], hi[3], mid[3];
  infernoColor(0.0, lo);
  infernoColor(1.0, hi);
  infernoColor(0.5, mid);
  EXPECT_NEAR(lo[0], 0.0015f, 1e-6f);
  EXPECT_NEAR(hi[1], 0.9984f, 1e-6f);
  double last = -1.0;
  for (int i = 0; i <= 100; ++i) {
    float c[3];
    infernoColor(i / 100.0, c);
    double y = 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];  // display luma: rises along the map
    EXPECT_GT(y, last - 1e-3) << i;
    last = y;
  }
  float clamped[3];
  infernoColor(7.0, clamped);
  EXPECT_EQ(clamped[0], hi[0]);
}

TEST(Compare, HeatMapKeepsThePixelsAndAddsTheScale) {
  std::vector<float> err(20 * 10, 0.0f);
  err[5] = 0.5f;  // the largest error: the top of the colour bar by default
  double scale = 0.0;
  ImageRGBA map = errorHeatMap(err, 20, 10, 0.0, &scale);
  EXPECT_DOUBLE_EQ(scale, 0.5);
  EXPECT_GE(map.width, 20);
  EXPECT_GT(map.height, 10 + 30);  // room for the caption, the bar and its labels
  const float* zero = &map.rgba[0];
  const float* top = &map.rgba[5 * 4];
  EXPECT_LT(zero[0], 0.01f);
  EXPECT_GT(top[0], zero[0] + 0.5f);  // inferno's top is bright
  errorHeatMap(err, 20, 10, 2.0, &scale);
  EXPECT_DOUBLE_EQ(scale, 2.0);  // a fixed scale stays as given
}

}  // namespace
}  // namespace diffenv
