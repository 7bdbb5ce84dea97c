// compare.cpp — verdicts against --min-psnr / --max-rmse and the false-colour error map with its colour bar.
#include "app/cli/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/cli/text_overlay.h"

namespace diffenv {

namespace {

// matplotlib's inferno at 17 evenly spaced points (display sRGB); CC0 (Nathaniel J. Smith, Stefan van der
// Walt, Eric Firing). Linear interpolation between them is within one 8-bit level of the full table.
constexpr float kInferno[17][3] = {
    {0.0015f, 0.0005f, 0.0139f}, {0.0423f, 0.0281f, 0.1411f}, {0.1293f, 0.0473f, 0.2908f}, {0.2383f, 0.0366f, 0.3964f},
    {0.3415f, 0.0623f, 0.4294f}, {0.4412f, 0.0993f, 0.4316f}, {0.5409f, 0.1347f, 0.4151f}, {0.6401f, 0.1714f, 0.3811f},
    {0.7357f, 0.2159f, 0.3302f}, {0.8224f, 0.2752f, 0.2661f}, {0.8943f, 0.3534f, 0.1936f}, {0.9470f, 0.4492f, 0.1153f},
    {0.9784f, 0.5579f, 0.0349f}, {0.9879f, 0.6753f, 0.0653f}, {0.9746f, 0.7977f, 0.2063f}, {0.9476f, 0.9174f, 0.4107f},
    {0.9884f, 0.9984f, 0.6449f}};

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The linear value of each 8-bit level under heatMapDisplay(), so the written PNG holds exactly the map.
const std::vector<float>& levelTable() {
  static const std::vector<float> table = [] {
    std::vector<float> t(256);
    for (int l = 0; l < 256; ++l) t[l] = linearForDisplayLevel(l, heatMapDisplay());
    return t;
  }();
  return table;
}

void setDisplayPixel(ImageRGBA& img, int x, int y, const float rgb[3]) {
  float* p = &img.rgba[(size_t(y) * img.width + x) * 4];
  for (int c = 0; c < 3; ++c) p[c] = levelTable()[std::clamp(int(std::lround(rgb[c] * 255.0f)), 0, 255)];
  p[3] = 1.0f;
}

}  // namespace

std::string coverageFields(const CompareResult& r) {
  if (r.coverageDiffers <= 0) return "";
  char buf[96];
  std::snprintf(buf, sizeof buf,
                std::isfinite(r.psnrSameCoverage) ? " coverage_differs=%d psnr_same_coverage=%.2f"
                                                  : " coverage_differs=%d psnr_same_coverage=%g",
                r.coverageDiffers, r.psnrSameCoverage);
  return buf;
}

CompareVerdict judgeComparison(const CompareResult& r, const CompareThresholds& t, const std::string& a,
                               const std::string& b) {
  char psnr[32], rmse[32];
  std::snprintf(psnr, sizeof psnr, std::isinf(r.psnrDisplay) ? "inf" : "%.2f", r.psnrDisplay);
  std::snprintf(rmse, sizeof rmse, "%.6g", r.rmseLinear);
  const std::string pair = a + " vs " + b + ": ";
  std::vector<std::string> misses;
  if (t.minPsnr && !(r.psnrDisplay >= *t.minPsnr))
    misses.push_back(std::string("psnr=") + psnr + " dB is below --min-psnr " + number(*t.minPsnr));
  if (t.maxRmse && !(r.rmseLinear <= *t.maxRmse))
    misses.push_back(std::string("rmse=") + rmse + " is above --max-rmse " + number(*t.maxRmse));
  CompareVerdict v;
  v.pass = misses.empty();
  if (!v.pass) {
    v.line = "FAIL: " + pair + misses[0];
    for (size_t i = 1; i < misses.size(); ++i) v.line += "; " + misses[i];
    if (r.coverageDiffers > 0) v.line += ";" + coverageFields(r);
    return v;
  }
  v.line = "ok: " + pair + "psnr=" + psnr + " dB";
  if (t.minPsnr) v.line += " (>= " + number(*t.minPsnr) + ")";
  v.line += std::string(", rmse=") + rmse;
  if (t.maxRmse) v.line += " (<= " + number(*t.maxRmse) + ")";
  if (r.coverageDiffers > 0) v.line += "," + coverageFields(r);
  return v;
}

void infernoColor(double x, float rgb[3]) {
  x = std::isfinite(x) ? std::clamp(x, 0.0, 1.0) : 1.0;
  const double f = x * 16.0;
  const int i = std::min(int(f), 15);
  const float w = float(f - i);
  for (int c = 0; c < 3; ++c) rgb[c] = kInferno[i][c] * (1.0f - w) + kInferno[i + 1][c] * w;
}

DisplaySettings heatMapDisplay() { return DisplaySettings{0.0f, DE_TONEMAP_CLAMP}; }

ImageRGBA errorHeatMap(const std::vector<float>& error, int width, int height, double scale, double* usedScale) {
  double maxErr = 0.0;
  for (float e : error) maxErr = std::max(maxErr, double(e));
  if (scale <= 0.0) scale = maxErr > 0.0 ? maxErr : 1.0;
  if (usedScale) *usedScale = scale;

  // The image, then a strip below it: caption, colour bar, labels. At least 300 px wide so labels fit.
  const int bar = 14, pad = 6, line = textHeight(13);
  const int outW = std::max(width, 300), strip = pad + line + pad + bar + pad + line + pad;
  ImageRGBA out;
  out.width = outW;
  out.height = height + strip;
  out.rgba.assign(size_t(out.width) * out.height * 4, 0.0f);
  for (size_t i = 3; i < out.rgba.size(); i += 4) out.rgba[i] = 1.0f;
  float rgb[3];
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      infernoColor(error[size_t(y) * width + x] / scale, rgb);
      setDisplayPixel(out, x, y, rgb);
    }
  const DisplaySettings display = heatMapDisplay();
  TextStyle style;
  style.pixelSize = 13;
  style.outline = 0.0f;
  int y = height + pad;
  drawText(out, display, "display error per pixel, max " + number(maxErr), pad, y, TextAlign::Left, style);
  y += line + pad;
  const int x0 = pad, x1 = outW - pad;
  for (int x = x0; x < x1; ++x) {
    infernoColor(double(x - x0) / std::max(1, x1 - x0 - 1), rgb);
    for (int k = 0; k < bar; ++k) setDisplayPixel(out, x, y + k, rgb);
  }
  y += bar + pad;
  drawText(out, display, "0", x0, y, TextAlign::Left, style);
  drawText(out, display, number(scale / 2.0), (x0 + x1) / 2, y, TextAlign::Center, style);
  drawText(out, display, number(scale), x1, y, TextAlign::Right, style);
  return out;
}

}  // namespace diffenv
