// fuzz_image.cpp — libFuzzer target for the image loaders: bytes -> a file in a private folder ->
// loadEnvironment (small EnvLimits) and readImage. The first byte picks the extension (% 3: .hdr, .exr,
// .png), which is what picks OIIO's reader; the rest is the file. Checked beyond ASan/UBSan: errors are one
// line naming the file; a loaded environment has a consistent, finite, non-negative mip chain within the
// limits; a read image has width x height x 4 values.
#include <cstdint>

#include "renderer/io/environment.h"
#include "renderer/io/image_io.h"
#include "tests/fuzz/fuzz_common.h"

using namespace diffenv;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[] = {".hdr", ".exr", ".png"};
  const std::string path = fuzz::privateDir() + "/image" + kExt[data[0] % 3];
  fuzz::writeFile(path, data + 1, size - 1);

  EnvLimits limits;
  limits.maxDimension = 1024;
  limits.maxPixels = 1 << 18;
  limits.maxFileBytes = 1 << 22;
  Result<Environment> env = loadEnvironment(path, limits);
  if (env) {
    const std::vector<EnvLevel>& levels = env->levels;
    if (levels.empty()) fuzz::broken("environment", "no levels");
    if (levels[0].width > limits.maxDimension || levels[0].height > limits.maxDimension ||
        (long long)levels[0].width * levels[0].height > limits.maxPixels)
      fuzz::broken("environment",
                   "over the limits: " + std::to_string(levels[0].width) + "x" + std::to_string(levels[0].height));
    for (size_t i = 0; i < levels.size(); ++i) {
      const EnvLevel& l = levels[i];
      if (l.width < 1 || l.height < 1 || l.rgba.size() != size_t(l.width) * size_t(l.height) * 4)
        fuzz::broken("environment", "level " + std::to_string(i) + " size");
      for (float v : l.rgba)
        if (!(v >= 0.0f && v <= kMaxRadiance)) fuzz::broken("environment", "texel " + std::to_string(v));
    }
    if (levels.back().width != 1 || levels.back().height != 1)
      fuzz::broken("environment", "mip chain does not end at 1x1");
  } else {
    fuzz::checkError(env.error(), path);
  }

  Result<LoadedImage> img = readImage(path);
  if (img) {
    const ImageRGBA& i = img->image;
    if (i.width < 1 || i.height < 1 || i.rgba.size() != size_t(i.width) * size_t(i.height) * 4)
      fuzz::broken("readImage", "size");
  } else {
    fuzz::checkError(img.error(), path);
  }
  std::remove(path.c_str());
  return 0;
}
