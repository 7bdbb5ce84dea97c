// oiio_input.cpp — opening an image with OpenImageIO by the reader its extension names; reading its pixels in bands.
#include "renderer/io/oiio_input.h"

#include <algorithm>

#include "renderer/core/strings.h"

namespace diffenv {

namespace {

// Rows [y0, y1) of the data window into `dst`, RGBA-strided; tiled files by whole tile rows.
bool readRows(OIIO::ImageInput& in, int y0, int y1, int channels, float* dst) {
  const OIIO::ImageSpec& s = in.spec();
  const OIIO::stride_t xstride = 4 * sizeof(float);
  if (s.tile_width > 0)
    return in.read_tiles(0, 0, s.x, s.x + s.width, s.y + y0, s.y + y1, s.z, s.z + 1, 0, channels, OIIO::TypeDesc::FLOAT,
                         dst, xstride);
  return in.read_scanlines(0, 0, s.y + y0, s.y + y1, s.z, 0, channels, OIIO::TypeDesc::FLOAT, dst, xstride);
}

}  // namespace

std::unique_ptr<OIIO::ImageInput> openImageInput(const std::string& path, std::string& error) {
  std::string ext = lowerExtension(path);
  std::unique_ptr<OIIO::ImageInput> in;
  if (ext.size() > 1) in = OIIO::ImageInput::create(ext.substr(1), false);
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  if (!in) {
    OIIO::geterror();  // drop "no reader for this extension"
    in = OIIO::ImageInput::open(path, &config);
    if (!in) error = OIIO::geterror();
    if (error.find("could not find a format reader") != std::string::npos) error = "unknown image format";
    return in;
  }
  OIIO::ImageSpec spec;
  if (!in->open(path, spec, config)) {
    error = in->geterror();
    return nullptr;
  }
  return in;
}

std::string readImageBands(OIIO::ImageInput& in, int channels, std::vector<float>& rgba) {
  const OIIO::ImageSpec& spec = in.spec();
  const int band = spec.tile_width > 0 ? spec.tile_height : 256;  // 256: a multiple of every EXR chunk height
  const size_t rowFloats = size_t(spec.width) * 4;
  rgba.clear();
  rgba.reserve(rowFloats * spec.height);
  for (int y0 = 0; y0 < spec.height; y0 += band) {
    const int y1 = std::min(spec.height, y0 + band);
    rgba.resize(rowFloats * y1);
    bool ok = readRows(in, y0, y1, channels, &rgba[rowFloats * y0]);
    std::string error = in.geterror();
    if (!ok || !error.empty()) return "corrupt or truncated pixel data: " + (error.empty() ? "read failed" : error);
  }
  return {};
}

}  // namespace diffenv
