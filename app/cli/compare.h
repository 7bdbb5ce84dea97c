// compare.h — `diffenv compare`: the figures, the pass/fail verdict against thresholds, the error heat map.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "renderer/io/image_io.h"

namespace diffenv {

struct CompareThresholds {
  std::optional<double> minPsnr;  // dB, display images: fail below
  std::optional<double> maxRmse;  // linear values: fail above
};

// One line for a golden-image test: "ok: A vs B: psnr=… dB (>= P), rmse=… (<= R)" or
// "FAIL: A vs B: psnr … dB is below --min-psnr P" (the first threshold missed, then any other).
struct CompareVerdict {
  bool pass = true;
  std::string line;
};
CompareVerdict judgeComparison(const CompareResult& r, const CompareThresholds& t, const std::string& a,
                               const std::string& b);

// Where pixels are covered differently (CompareResult::coverageDiffers > 0): " coverage_differs=N
// psnr_same_coverage=P" (P in dB, inf or nan), else "" (identical coverage: the line is as it always was).
// Its names hold no "psnr=", so scripts reading psnr= find the whole image's.
std::string coverageFields(const CompareResult& r);

// The inferno colour map (matplotlib's, CC0) at x in [0, 1]: display sRGB in [0, 1].
void infernoColor(double x, float rgb[3]);

// A false-colour image of the per-pixel display error (displayErrorMap) with its scale drawn below it: a
// colour bar from 0 to `scale` (<= 0: the largest error in the image) with labelled ends and middle. Linear
// values meant for writeImage with heatMapDisplay() (no exposure, the clamp curve), so the PNG shows exactly
// the colour map.
ImageRGBA errorHeatMap(const std::vector<float>& error, int width, int height, double scale, double* usedScale);
DisplaySettings heatMapDisplay();

}  // namespace diffenv
