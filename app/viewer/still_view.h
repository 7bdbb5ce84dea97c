// still_view.h — the still view's refinement: when its running mean has converged (the loop then rests),
// and how a heavy still frame is drawn in bands of rows, so that no submission holds the GPU long and a
// grab is answered within two target intervals.
#pragma once
#include <cstdint>
#include <vector>

#include "app/viewer/converge.h"
#include "renderer/core/settings.h"
#include "renderer/io/image_io.h"

namespace diffenv {

struct Renderer;

struct StillView {
  uint32_t nextTest = kFirstConvergenceTest;  // frames at the next test (its snapshot at half of them)
  ImageRGBA snapshot;                         // the target after nextTest / 2 frames
  ImageRGBA last;                             // the target the last test judged (kept to judge it again)
  bool tested = false;
  ConvergenceEstimate estimate;  // the last test's
  bool converged = false;
  uint32_t frames = 0;      // the mean's frames when it converged
  double startedAt = 0.0;   // when the mean restarted
  double seconds = 0.0;     // from the restart to convergence
  DisplaySettings display;  // what the last test judged through
  bool reported = false;    // -v said it
};

// A new running mean began (its first frame drawn now).
void restartStillView(StillView& v, double now);

// After the fence of the last submission, the mean at r.accumulated frames: takes the readbacks the test
// needs and runs it; for prefiltered frames with their exact levels, the build's estimate after the first
// frame (no correction frames when it is already below half a code value). A display change judges the
// last two readbacks again. `samples`: per frame. Does nothing once converged.
void updateStillView(StillView& v, Renderer& r, const DisplaySettings& display, uint32_t samples, double now);

// What the still bands of one kind (loop.cpp's BandKey: estimator, samples, target size) measured, row by
// row: each row's time is its band's GPU time over the band's rows (the band's fixed cost, geometry and
// submission, included), 0 where no band has drawn it. Rows differ several-fold (a row of sky is one lookup a
// pixel, a row through the sphere at 64 spp 64), so a band is sized from the rows it will draw, measured
// on the frames before (a still view draws the same rows again), not from the band before it.
struct RowCosts {
  std::vector<float> ms;  // per row of the target (empty: nothing measured)
  uint32_t lastRows = 0;  // the rows of the last band measured
};
// A band [begin, end) of a target `height` rows high took gpuMs: its rows take that time per row, or keep a
// part of a dearer earlier figure (kRowCostDecay a measurement: a rise counts at once, a fall over a few
// frames, since a loaded machine's band time swings several-fold). A new height starts afresh.
inline constexpr float kRowCostDecay = 0.75f;
void measureBand(RowCosts& c, uint32_t height, uint32_t begin, uint32_t end, double gpuMs);

// The next band of a still frame drawn in bands of rows, from row `from` of `height`: the rows whose
// predicted times sum to at most kBandShare of the target interval, the whole rest when it fits. A row's
// predicted time is the dearest measured within kMaxBands' band height of it (the view may have moved a
// little since); a row with none measured near it costs the dearest measured anywhere, and a band takes at
// most twice the last band's rows of those (a probe of one row's figures sized from the sky above must not
// run through the sphere: a 347-row band of 109 ms where 16.5 were planned); with nothing measured a probe
// band of the fewest rows. So the band in flight when a grab comes, the still frame's present and one moving
// frame fit in two intervals. Rows [from, returned end); at least one row, at most kMaxBands a frame
// (height / 64 rows).
inline constexpr double kBandShare = 0.5;
inline constexpr uint32_t kMaxBands = 64;
uint32_t stillBandEnd(const RowCosts& c, double targetMs, uint32_t from, uint32_t height);

// The next submission's rows: a moving frame (the budget's choice, or a restart right after a restarted
// frame was abandoned: inputs changing at every iteration) whole (`whole`); a still frame band after band from
// `row` (0: between frames); a restart of the mean (a change of camera or shading, of what the budget draws,
// the mean's frame count changed under it) abandons the rest of a frame under way at once, between two
// bands, so that a grab waits at most for the band in flight.
struct BandPlan {
  uint32_t begin = 0, end = 0;
  bool last = true;  // the submission completes its frame (it presents)
};
BandPlan nextBand(uint32_t row, bool restart, bool whole, const RowCosts& c, double targetMs, uint32_t height);

}  // namespace diffenv
