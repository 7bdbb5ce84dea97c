// image_io.h — writing renders (PNG tone-mapped sRGB, EXR linear), reading them back and comparing them, via OIIO.
#pragma once
#include <string>
#include <vector>

#include "renderer/core/image.h"
#include "renderer/core/result.h"
#include "renderer/core/settings.h"

namespace diffenv {

enum class ExrPixel { Half, Float };

struct WriteOptions {
  DisplaySettings display;  // for PNG (and any 8-bit format): exposure and tone curve
  ExrPixel exrPixel = ExrPixel::Half;
  bool overwrite = true;  // false: refuse to replace an existing file
};

// Writes by extension: .png (8-bit sRGB through kernel.glsl's displayColor), .exr (linear half or
// float, RGBA). Atomic: a temporary file in the same folder, then rename. Errors name the file.
Result<bool> writeImage(const std::string& path, const ImageRGBA& image, const WriteOptions& opts = {});

// The 8-bit display image of a linear image (RGBA, alpha copied), exactly what writeImage puts in a PNG.
std::vector<unsigned char> toDisplay8(const ImageRGBA& image, const DisplaySettings& display);

// Reads any image OIIO reads. `isDisplay` is set for 8/16-bit integer files (PNG, JPEG: values are
// display-referred sRGB), clear for float files (EXR, HDR: linear radiance). Checks the header first.
struct LoadedImage {
  ImageRGBA image;  // as stored, channels expanded to RGBA
  bool isDisplay = false;
  bool hasAlpha = false;  // the file has an alpha channel (else alpha is 1)
};
Result<LoadedImage> readImage(const std::string& path);

struct CompareResult {
  double rmseLinear = 0;   // RMS over R, G, B of linear values
  double psnrDisplay = 0;  // dB, of the tone-mapped sRGB images in [0, 1] (inf when identical)
  double maxDisplayError = 0;
  int width = 0;
  int height = 0;
  // When both images have alpha and a pixel of either is not covered (alpha <= 1/2): the pixels covered
  // (alpha > 1/2) in one and not in the other, and the PSNR over the pixels covered alike (inf when they
  // are identical; nan when there are none). A pixel on a silhouette that only one image covers, model
  // against background, can outweigh all the rest.
  int coverageDiffers = -1;  // -1: not both with alpha, or both covered everywhere
  double psnrSameCoverage = 0;
};

// RMSE on linear values and PSNR on tone-mapped images, with OIIO's ImageBufAlgo::compare; the coverage
// figures when both have alpha.
// Float images are tone-mapped with `display`; display images are used as they are for PSNR and
// decoded with the sRGB curve for RMSE. Sizes must match.
Result<CompareResult> compareImages(const LoadedImage& a, const LoadedImage& b, const DisplaySettings& display = {});

// The per-pixel error behind psnrDisplay: the RMS over R, G, B of the difference of the two display images
// (values in [0, 1]), width x height, row 0 at the top. Sizes must match.
Result<std::vector<float>> displayErrorMap(const LoadedImage& a, const LoadedImage& b,
                                           const DisplaySettings& display = {});

}  // namespace diffenv
