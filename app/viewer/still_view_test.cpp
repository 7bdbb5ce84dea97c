// still_view_test.cpp — the bands a heavy still frame is drawn in (the convergence test itself:
// converge_test.cpp; the bands' pixels: tests/stability/gpu_mirror_test.cpp, FrameInBandsIsTheWholeFrame).
#include "app/viewer/still_view.h"

#include <gtest/gtest.h>

namespace diffenv {
namespace {

TEST(StillView, AFrameWithinTheTargetIsOneBand) {
  EXPECT_EQ(stillBands(20.0, 33.0, 720), 1u);
  EXPECT_EQ(stillBands(33.0, 33.0, 720), 1u);
  EXPECT_EQ(stillBands(-1.0, 33.0, 720), 4u) << "nothing measured yet: a few bands";
  EXPECT_EQ(stillBands(-1.0, 33.0, 2), 2u) << "at most one per row";
}

TEST(StillView, AHeavyFrameIsSplitIntoBandsOfHalfTheTarget) {
  const double target = 33.0;
  for (double ms : {40.0, 100.0, 300.0, 520.0}) {
    const uint32_t n = stillBands(ms, target, 720);
    EXPECT_GT(n, 1u) << ms;
    EXPECT_LE(ms / n, kBandShare * target + 1e-9) << ms;
  }
  EXPECT_EQ(stillBands(1e6, target, 720), 64u) << "capped";
  EXPECT_EQ(stillBands(1e6, target, 10), 10u) << "never more bands than rows";
}

TEST(StillView, BandsCoverEveryRowOnce) {
  for (uint32_t height : {1u, 7u, 61u, 720u})
    for (uint32_t n : {1u, 3u, 7u, 64u}) {
      if (n > height) continue;
      uint32_t next = 0;
      for (uint32_t b = 0; b < n; ++b) {
        const auto [first, end] = bandRows(b, n, height);
        EXPECT_EQ(first, next) << height << " " << n << " " << b;
        EXPECT_GT(end, first) << "no empty band";
        next = end;
      }
      EXPECT_EQ(next, height);
    }
}

}  // namespace
}  // namespace diffenv
