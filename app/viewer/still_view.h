// still_view.h — the still view's refinement: when its running mean has converged (the loop then rests),
// and how a heavy still frame is drawn in bands of rows, so that no submission holds the GPU long and a
// grab is answered within two target intervals.
#pragma once
#include <cstdint>
#include <utility>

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

// The next band of a still frame drawn in bands of rows, from row `from` of `height`: as many rows as fit in
// kBandShare of the target interval at the time per row measured on the last band of a still frame of the
// same kind (msPerRow > 0; it includes the band's fixed cost: geometry, submission), the whole rest when it
// fits; with nothing measured (msPerRow <= 0) a probe band of the fewest rows, which measures it (a
// prediction from other estimators' frames was 10x off under load: a 64 spp band of 171 rows took 127 ms).
// So the band in flight when a grab comes, the still frame's present and one moving frame fit in two
// intervals. Rows [from, returned end); at least one row, at most kMaxBands a frame (height / 64 rows).
inline constexpr double kBandShare = 0.5;
inline constexpr uint32_t kMaxBands = 64;
uint32_t stillBandEnd(double msPerRow, double targetMs, uint32_t from, uint32_t height);

// The next submission's rows: a moving frame (the budget's choice, or a restart right after a restarted
// frame was abandoned: inputs changing at every iteration) whole (`whole`); a still frame band after band from
// `row` (0: between frames); a restart of the mean (a change of camera or shading, of what the budget draws,
// the mean's frame count changed under it) abandons the rest of a frame under way at once, between two
// bands, so that a grab waits at most for the band in flight.
struct BandPlan {
  uint32_t begin = 0, end = 0;
  bool last = true;  // the submission completes its frame (it presents)
};
BandPlan nextBand(uint32_t row, bool restart, bool whole, double msPerRow, double targetMs, uint32_t height);

}  // namespace diffenv
