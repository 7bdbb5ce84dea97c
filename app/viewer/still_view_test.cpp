// still_view_test.cpp — the bands a heavy still frame is drawn in: sized from the measured time per row, abandoned
// by a restart (the convergence test itself: converge_test.cpp; the bands' pixels:
// tests/stability/gpu_mirror_test.cpp, FrameInBandsIsTheWholeFrame).
#include "app/viewer/still_view.h"

#include <gtest/gtest.h>

namespace diffenv {
namespace {

TEST(StillView, AMeasuredFrameWithinHalfTheTargetIsOneBand) {
  EXPECT_EQ(stillBandEnd(15.0 / 720.0, 33.0, 0, 720), 720u);
  // A whole frame of one target interval is not one band: it, its present and a moving frame would take
  // more than two intervals after a grab.
  EXPECT_EQ(stillBandEnd(33.0 / 720.0, 33.0, 0, 720), 360u);
  EXPECT_EQ(stillBandEnd(-1.0, 33.0, 0, 720), 12u) << "nothing measured yet: a probe of the fewest rows";
  EXPECT_EQ(stillBandEnd(-1.0, 33.0, 0, 2), 1u) << "at least one row";
}

TEST(StillView, BandsAreSizedFromTheMeasuredTimePerRow) {
  const double target = 33.0;
  // A 64 spp band measured 0.75 ms a row (its fixed cost included): bands of floor(16.5 / 0.75) = 22 rows.
  EXPECT_EQ(stillBandEnd(0.75, target, 0, 720), 22u);
  for (double perRow : {0.05, 0.2, 0.5, 1.0}) {
    const uint32_t rows = stillBandEnd(perRow, target, 0, 720);
    EXPECT_LE(rows * perRow, kBandShare * target + 1e-9) << perRow;
    EXPECT_GE(rows, 720u / kMaxBands) << perRow;
  }
  EXPECT_EQ(stillBandEnd(1e3, target, 0, 720), (720u + kMaxBands - 1) / kMaxBands) << "at most 64 bands a frame";
  EXPECT_EQ(stillBandEnd(0.5, target, 700, 720), 720u) << "the last band: what is left";
  EXPECT_EQ(stillBandEnd(0.5, target, 720, 720), 720u);
}

TEST(StillView, BandsCoverEveryRowOnceAndARestartAbandonsTheFrame) {
  for (uint32_t height : {1u, 7u, 61u, 720u})
    for (double perRow : {-1.0, 0.01, 0.3, 5.0}) {
      uint32_t row = 0, bands = 0;
      BandPlan b;
      do {
        b = nextBand(row, false, false, perRow, 33.0, height);
        EXPECT_EQ(b.begin, row) << height << " " << perRow;
        EXPECT_GT(b.end, b.begin) << "no empty band";
        row = b.end;
        ++bands;
      } while (!b.last);
      EXPECT_EQ(row, height);
      EXPECT_LE(bands, kMaxBands);
    }
  // Half-way through a frame: a restart (a grab's first event) starts a new frame at row 0; the budget's
  // moving frame is drawn whole in one submission.
  const BandPlan next = nextBand(360, true, false, 0.5, 33.0, 720);
  EXPECT_EQ(next.begin, 0u);
  EXPECT_EQ(next.end, 33u);
  const BandPlan moving = nextBand(360, true, true, 0.5, 33.0, 720);
  EXPECT_EQ(moving.begin, 0u);
  EXPECT_EQ(moving.end, 720u);
  EXPECT_TRUE(moving.last);
  EXPECT_EQ(nextBand(360, false, false, 0.5, 33.0, 720).begin, 360u) << "no restart: the frame goes on";
}

}  // namespace
}  // namespace diffenv
