// still_view_test.cpp — the bands a heavy still frame is drawn in: sized from each row's measured time, abandoned
// by a restart (the convergence test itself: converge_test.cpp; the bands' pixels:
// tests/stability/gpu_mirror_test.cpp, FrameInBandsIsTheWholeFrame).
#include "app/viewer/still_view.h"

#include <gtest/gtest.h>

namespace diffenv {
namespace {

// Every row measured at perRow (a frame drawn before, of uniform rows).
RowCosts uniform(double perRow, uint32_t height) { return RowCosts{std::vector<float>(height, float(perRow)), height}; }

// The true cost of the rows [from, end) of a frame whose rows cost `cost(r)`.
template <class F>
double costOf(uint32_t from, uint32_t end, F cost) {
  double sum = 0.0;
  for (uint32_t r = from; r < end; ++r) sum += cost(r);
  return sum;
}

TEST(StillView, AMeasuredFrameWithinHalfTheTargetIsOneBand) {
  EXPECT_EQ(stillBandEnd(uniform(15.0 / 720.0, 720), 33.0, 0, 720), 720u);
  // A whole frame of one target interval is not one band: it, its present and a moving frame would take
  // more than two intervals after a grab.
  EXPECT_EQ(stillBandEnd(uniform(33.0 / 720.0, 720), 33.0, 0, 720), 360u);
  EXPECT_EQ(stillBandEnd(RowCosts{}, 33.0, 0, 720), 12u) << "nothing measured yet: a probe of the fewest rows";
  EXPECT_EQ(stillBandEnd(RowCosts{}, 33.0, 0, 2), 1u) << "at least one row";
  EXPECT_EQ(stillBandEnd(uniform(0.01, 360), 33.0, 0, 720), 12u) << "figures of another height are not this frame's";
}

TEST(StillView, BandsAreSizedFromTheMeasuredTimePerRow) {
  const double target = 33.0;
  // A 64 spp band measured 0.75 ms a row (its fixed cost included): bands of floor(16.5 / 0.75) = 22 rows.
  EXPECT_EQ(stillBandEnd(uniform(0.75, 720), target, 0, 720), 22u);
  for (double perRow : {0.05, 0.2, 0.5, 1.0}) {
    const uint32_t rows = stillBandEnd(uniform(perRow, 720), target, 0, 720);
    EXPECT_LE(rows * perRow, kBandShare * target + 1e-6) << perRow;
    EXPECT_GE(rows, 720u / kMaxBands) << perRow;
  }
  EXPECT_EQ(stillBandEnd(uniform(1e3, 720), target, 0, 720), (720u + kMaxBands - 1) / kMaxBands)
      << "at most 64 bands a frame";
  EXPECT_EQ(stillBandEnd(uniform(0.5, 720), target, 700, 720), 720u) << "the last band: what is left";
  EXPECT_EQ(stillBandEnd(uniform(0.5, 720), target, 720, 720), 720u);
}

// The case the benchmark's grab met: the sky rows above the sphere cost 0.05 ms, the sphere's rows at 64 spp
// 0.31. Sized from the sky band before it, a band ran 347 rows into the sphere (109 ms where 16.5 were
// planned). From each row's own figure on the frame before, every band keeps to its share, near the sphere too.
TEST(StillView, DearRowsMeasuredOnTheFrameBeforeBoundTheBand) {
  const auto cost = [](uint32_t r) { return r >= 200 && r < 560 ? 0.31 : 0.05; };
  RowCosts c;
  c.ms.assign(720, 0.0f);
  for (uint32_t r = 0; r < 720; ++r) c.ms[r] = float(cost(r));
  c.lastRows = 50;
  const double share = kBandShare * 33.0;
  for (uint32_t from = 0; from < 720;) {
    const uint32_t end = stillBandEnd(c, 33.0, from, 720);
    ASSERT_GT(end, from);
    EXPECT_LE(costOf(from, end, cost), share + 1e-6) << "band from " << from << " to " << end;
    from = end;
  }
  // A row's figure is the dearest within a band's height of it: a sphere that moved a few rows since is still
  // priced right.
  const uint32_t end = stillBandEnd(c, 33.0, 150, 720);
  EXPECT_LE(costOf(150, end, [](uint32_t r) { return r >= 190 && r < 550 ? 0.31 : 0.05; }), share + 1e-6);
}

// The first frame of a kind: only the probe's rows (sky) are measured. Rows with nothing measured near them cost
// the dearest figure, and a band takes at most twice the last band's rows of them, so a cheap probe does not
// size a band through the unmeasured sphere.
TEST(StillView, UnmeasuredRowsGrowAtMostTwiceTheLastBand) {
  RowCosts c;
  measureBand(c, 720, 0, 12, 12 * 0.05);
  EXPECT_EQ(c.lastRows, 12u);
  // Rows 12..23 lie within a band's height (12 rows) of the measured ones; then 24 unmeasured rows.
  EXPECT_EQ(stillBandEnd(c, 33.0, 12, 720), 48u);
  measureBand(c, 720, 12, 48, 36 * 0.05);
  EXPECT_EQ(stillBandEnd(c, 33.0, 48, 720), 48u + 12u + 72u) << "the next: twice the 36-row band";
}

TEST(StillView, ARowKeepsPartOfADearerFigureAndARiseCountsAtOnce) {
  RowCosts c;
  measureBand(c, 100, 0, 10, 10.0);  // 1 ms a row
  EXPECT_FLOAT_EQ(c.ms[5], 1.0f);
  EXPECT_FLOAT_EQ(c.ms[10], 0.0f) << "rows not drawn stay unmeasured";
  measureBand(c, 100, 0, 10, 2.0);  // 0.2 ms a row: the machine got quieter
  EXPECT_FLOAT_EQ(c.ms[5], kRowCostDecay);
  measureBand(c, 100, 0, 10, 30.0);  // 3 ms a row: loaded
  EXPECT_FLOAT_EQ(c.ms[5], 3.0f);
  measureBand(c, 100, 5, 200, 0.0);  // no GPU time: nothing learnt
  EXPECT_FLOAT_EQ(c.ms[5], 3.0f);
  measureBand(c, 50, 0, 10, 10.0);  // another height: afresh
  EXPECT_EQ(c.ms.size(), 50u);
  EXPECT_FLOAT_EQ(c.ms[20], 0.0f);
}

TEST(StillView, BandsCoverEveryRowOnceAndARestartAbandonsTheFrame) {
  for (uint32_t height : {1u, 7u, 61u, 720u})
    for (double perRow : {-1.0, 0.01, 0.3, 5.0}) {
      const RowCosts c = perRow > 0.0 ? uniform(perRow, height) : RowCosts{};
      uint32_t row = 0, bands = 0;
      BandPlan b;
      do {
        b = nextBand(row, false, false, c, 33.0, height);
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
  const RowCosts c = uniform(0.5, 720);
  const BandPlan next = nextBand(360, true, false, c, 33.0, 720);
  EXPECT_EQ(next.begin, 0u);
  EXPECT_EQ(next.end, 33u);
  const BandPlan moving = nextBand(360, true, true, c, 33.0, 720);
  EXPECT_EQ(moving.begin, 0u);
  EXPECT_EQ(moving.end, 720u);
  EXPECT_TRUE(moving.last);
  EXPECT_EQ(nextBand(360, false, false, c, 33.0, 720).begin, 360u) << "no restart: the frame goes on";
}

}  // namespace
}  // namespace diffenv
