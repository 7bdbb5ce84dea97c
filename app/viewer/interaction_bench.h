// interaction_bench.h — `diffenv --benchmark-interaction -o DIR`: a fixed input script played into the real
// window through the input layer (app/viewer/window.h's pointer entry points) and the panel's own setters
// (app/viewer/ui.h), timing every presented frame.
//
// The script, after a warm-up and a measurement of the headless mirror frame at the window's size:
// orbit 5 s (a steady left drag), the roughness slider 0 -> 1 -> 0 over 4 s, 3 s still, the checker
// switched on, 2 s still; grab: the paper estimator at 64 spp, then four times 2 s still and a drag of
// 0.5 s (the latency from the press to the first frame drawn with it); rest: the estimator switched to
// prefiltered, still until the view has converged, then 5 s more (the process's CPU time, the frames
// drawn). Each phase lasts at least one frame, three with --quick, which runs it at a fifth of the length.
// Then the mirror frame again, the converged image of every 10th moving frame's state (orbit and slider;
// --quick: every 2nd) against what the window showed, and the viewer exits 0. DIR/frames.csv has one row per presented frame,
// DIR/summary.json the percentiles per phase, DIR/moving/NNNN.png and .json the frames compared and their
// recipes (benchmark figures, never a test).
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "app/viewer/timing.h"

namespace diffenv {

struct ViewerSession;
struct ViewerOptions;

struct BenchPhase {
  const char* name;
  double seconds;  // rest: the measurement after convergence
};

struct InteractionBench;

// Checks and creates DIR (InputError: exit 2) before any window opens.
std::shared_ptr<InteractionBench> createInteractionBench(const ViewerOptions& o);

// At the top of a frame-loop iteration, with no frame in flight: measures the mirror frame when it is
// due (after the warm-up, and after the script), captures a moving frame that is due, and closes the
// window once done. True when it drew or read back (no frame interval spans that).
bool benchBetweenFrames(InteractionBench& b, ViewerSession& s, double now);
// What the loop did between the submission in flight and this moment (a grab's latency split by path).
struct LoopProbe {
  double fenceMs = 0.0;                   // the wait for the submission in flight, at the top of the iteration
  double betweenMs = 0.0;                 // then the work between frames (the still view's test and readbacks)
  bool inFlight = false;                  // a submission was in flight
  bool inFlightPresented = false;         // ... and presented (a whole still frame or its last band)
  uint32_t inFlightRows = 0, height = 0;  // its rows of the target's rows (0: a panel-only frame)
  double inFlightGpuMs = -1.0;            // its renderer GPU time
};
// Before the events are polled, and again after an event wait: this moment's input of the script.
void benchInject(InteractionBench& b, ViewerSession& s, double now, const LoopProbe& probe = {});
// Seconds until the script next does something (a waiting loop waits no longer than this).
double benchNextEvent(const InteractionBench& b, double now);
// Each presented frame, once its GPU times are known (before the next input is injected: the frame
// belongs to the phase of the input it showed).
void benchRecord(InteractionBench& b, const FrameRecord& f, double presentedAt);
// After the window closed: the converged images of the captured states, DIR/moving, frames.csv and
// summary.json. Throws InputError when they cannot be written.
void writeBenchResults(InteractionBench& b, ViewerSession& s);

// The phases of the script in order, at full length (quick: a fifth of each).
std::vector<BenchPhase> benchScript(bool quick);
// The grab phase: cycles of `stillS` still, then a drag of `dragS`.
struct GrabSchedule {
  int cycles = 4;
  double stillS = 2.0, dragS = 0.5;
};
GrabSchedule grabSchedule(bool quick);
inline constexpr uint32_t kGrabSamples = 64;  // the paper estimator's samples per pixel while it waits
// The phase after `phase` has run `inPhase` seconds and `frames` frames: the next one once both its
// time and minFrames are reached (script.size(): done). Quick runs ask for a few frames per phase, so
// that a loaded machine still shows every phase. (The rest phase ends on its own condition.)
size_t benchAdvance(const std::vector<BenchPhase>& script, size_t phase, double inPhase, uint32_t frames,
                    uint32_t minFrames);
// The slider's position `t` seconds into a sweep of `seconds`: 0 -> 1 -> 0.
float sliderSweep(double t, double seconds);
// Nearest-rank percentile (p in [0, 100]) of `v`; 0 for an empty one.
double percentile(std::vector<double> v, double p);
// PSNR in dB of two 8-bit images of `values` values each (peak 255; infinity when equal).
double psnr8(const uint8_t* a, const uint8_t* b, size_t values);

}  // namespace diffenv
