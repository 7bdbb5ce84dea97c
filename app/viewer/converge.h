// converge.h — when the still view may stop drawing: another frame of the running mean could not change
// the display, judged by the mean's per-pixel standard error estimated from the frames themselves.
//
// The running mean after N frames, M_N, and after N / 2, M_{N/2}, differ by D = (M' - M_{N/2}) / 2 where
// M' is the mean of the second half's frames: for independent frames Var(D) = Var(M_N), so D is a sample of
// the mean's own error. Taken in display units (exposure, tone curve, sRGB encode: the change on screen)
// and its square averaged over 3x3 pixels (independent samples, since every pixel has its own seed), that is
// the standard error of what the pixel shows; the mean has converged when it is below half a code value
// (0.5 / 255) for all but kNegligibleShare of the pixels. Nothing but two readbacks of the target.
#pragma once
#include <cstdint>
#include <string>

#include "renderer/core/settings.h"
#include "renderer/io/image_io.h"

namespace diffenv {

inline constexpr double kHalfCodeValue = 0.5 / 255.0;
inline constexpr double kNegligibleShare = 1e-3;       // pixels that may still be above it (fireflies)
inline constexpr uint32_t kFirstConvergenceTest = 16;  // the first test: M_16 against M_8

struct ConvergenceEstimate {
  double above = 1.0;  // share of the pixels tested whose standard error is over half a code value
  double ratio = 1e9;  // the (1 - kNegligibleShare) quantile of standard error / half a code value
  bool converged = false;
  uint32_t framesNeeded = 0;  // predicted frame count at which it converges (error ~ 1 / sqrt(frames))
};

// The test of `now` (the target after `frames` frames, an even count) against `half` (after frames / 2).
ConvergenceEstimate estimateConvergence(const ImageRGBA& now, const ImageRGBA& half, uint32_t frames,
                                        const DisplaySettings& display);

// When to test next after an estimate at `frames`: near its prediction, but at least twice and at most 8x as
// many frames (an estimate from few frames is itself noisy); always even (its snapshot at half of it).
uint32_t nextConvergenceTest(const ConvergenceEstimate& e, uint32_t frames);

// The prefiltered estimator's error estimate (its build's: the first frame's display RMS error d, a
// corrected sample's variance v, the first frame weighing `firstWeight` corrected frames of `samples`
// samples): display RMS error of the mean after `frames` frames. firstWeight, d and v as the renderer has
// them (renderer/gpu/renderer.h: prefilteredError).
double prefilteredMeanError(double d, double v, double firstWeight, uint32_t samples, uint32_t frames);

// What the panel says: "converged after N frames (S spp) in X s" or the running estimate.
std::string convergenceLine(bool converged, uint32_t frames, uint32_t samples, double seconds,
                            const ConvergenceEstimate& e, bool tested);

}  // namespace diffenv
