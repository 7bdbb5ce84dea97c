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

// The bands a still frame predicted to take renderMs is drawn in: one when it fits the target interval (a
// grab waits for it and one moving frame: two intervals), else each at most kBandShare of the target (4
// when nothing is measured yet), at most one per row.
inline constexpr double kBandShare = 0.5;
uint32_t stillBands(double renderMs, double targetMs, uint32_t height);
// Rows [first, second) of band b of n over `height` rows.
std::pair<uint32_t, uint32_t> bandRows(uint32_t b, uint32_t n, uint32_t height);

}  // namespace diffenv
