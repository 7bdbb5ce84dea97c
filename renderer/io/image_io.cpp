// image_io.cpp — writing renders (PNG/JPEG display-referred, EXR/HDR linear), reading and comparing them via OIIO.
#include "renderer/io/image_io.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>
#include <new>
#include <system_error>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "renderer/core/shading.h"
#include "renderer/core/strings.h"
#include "renderer/io/hdr_header.h"
#include "renderer/io/oiio_input.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;

constexpr int kReadMaxDimension = 16384;
constexpr long long kReadMaxPixels = 64ll << 20;
constexpr long long kReadMaxFileBytes = 4ll << 30;
constexpr float kHalfMax = 65504.0f;

// OIIO messages may span several lines; ours are one line.
std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? std::string("unknown error") : s;
}

template <class T>
Result<T> failFor(const std::string& path, const std::string& cause) {
  return Result<T>::fail(path + ": " + oneLine(cause));
}

bool validBuffer(const ImageRGBA& image) {
  return image.width > 0 && image.height > 0 && image.rgba.size() == size_t(image.width) * size_t(image.height) * 4;
}

// ---- display transform ----------------------------------------------------------------------------------

unsigned char quantize(double c) {
  if (!(c > 0.0)) return 0;  // also NaN
  if (c >= 1.0) return 255;
  return static_cast<unsigned char>(std::lround(c * 255.0));
}

double srgbToLinear(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

// ---- writing --------------------------------------------------------------------------------------------

enum class Format { Png, Jpeg, Exr, Hdr, Unknown };

Format formatOf(const std::string& ext) {
  if (ext == ".png") return Format::Png;
  if (ext == ".jpg" || ext == ".jpeg") return Format::Jpeg;
  if (ext == ".exr") return Format::Exr;
  if (ext == ".hdr") return Format::Hdr;
  return Format::Unknown;
}

// A unique hidden name next to `path` that keeps the real extension last, so OIIO picks the format.
fs::path tempPathFor(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  std::string name(1, '.');
  name += path.stem().string();
  name += ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(counter.fetch_add(1));
  name += path.extension().string();
  return path.parent_path() / name;
}

// Pixels and their layout, ready for ImageOutput::write_image.
struct Encoded {
  OIIO::ImageSpec spec;
  std::vector<unsigned char> bytes;  // 8-bit formats
  std::vector<float> floats;         // float formats
  OIIO::stride_t xstride = OIIO::AutoStride;
};

Encoded encode(Format format, const ImageRGBA& image, const WriteOptions& opts) {
  Encoded e;
  if (format == Format::Png || format == Format::Jpeg) {
    const int channels = format == Format::Png ? 4 : 3;
    e.spec = OIIO::ImageSpec(image.width, image.height, channels, OIIO::TypeDesc::UINT8);
    e.spec.attribute("oiio:ColorSpace", "sRGB");
    e.spec.attribute("oiio:UnassociatedAlpha", 1);  // store the bytes as they are, no un-premultiplying
    if (format == Format::Jpeg) e.spec.attribute("Compression", "jpeg:95");
    e.bytes = toDisplay8(image, opts.display);
    e.xstride = 4;
    return e;
  }
  const bool half = format == Format::Exr && opts.exrPixel == ExrPixel::Half;
  const int channels = format == Format::Exr ? 4 : 3;
  e.spec = OIIO::ImageSpec(image.width, image.height, channels, half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  e.spec.attribute("oiio:ColorSpace", "linear");
  if (format == Format::Exr) e.spec.attribute("compression", "zip");
  e.floats = image.rgba;
  // Half floats: clamp to the largest finite half instead of overflowing to Inf (NaN stays NaN).
  if (half)
    for (float& v : e.floats) v = std::clamp(v, -kHalfMax, kHalfMax);
  e.xstride = 4 * sizeof(float);
  return e;
}

// Writes `e` to `file` (the temporary); the error is one line without the path.
std::string writeEncoded(const fs::path& file, const Encoded& e) {
  auto out = OIIO::ImageOutput::create(file.string());
  if (!out) return "no image writer: " + OIIO::geterror();
  if (!out->open(file.string(), e.spec)) return out->geterror();
  const void* data = e.bytes.empty() ? static_cast<const void*>(e.floats.data()) : e.bytes.data();
  OIIO::TypeDesc type = e.bytes.empty() ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
  bool ok = out->write_image(type, data, e.xstride);
  ok = out->close() && ok;
  if (!ok || out->has_error()) {
    std::string err = out->geterror();
    return err.empty() ? "write failed" : err;
  }
  return {};
}

// Moves the finished temporary onto the destination; without overwrite, link() refuses atomically.
std::string commitTemp(const fs::path& temp, const fs::path& dest, bool overwrite) {
  if (overwrite) {
    std::error_code ec;
    fs::rename(temp, dest, ec);
    return ec ? "cannot rename the temporary file: " + ec.message() : std::string();
  }
  if (::link(temp.c_str(), dest.c_str()) == 0) {
    ::unlink(temp.c_str());
    return {};
  }
  int err = errno;
  if (err == EEXIST) return "already exists (overwrite is off)";
  return std::string("cannot create: ") + std::strerror(err);
}

std::string checkDestination(const fs::path& dest, bool overwrite) {
  fs::path dir = dest.parent_path().empty() ? fs::path(".") : dest.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return "directory " + dir.string() + " does not exist";
  if (::access(dir.c_str(), W_OK) != 0) return "directory " + dir.string() + " is not writable";
  if (fs::is_directory(dest, ec)) return "is a directory";
  if (!overwrite && fs::exists(fs::symlink_status(dest, ec))) return "already exists (overwrite is off)";
  return {};
}

// ---- reading --------------------------------------------------------------------------------------------

std::string checkSpec(const OIIO::ImageSpec& s) {
  const std::string claim = "header claims " + std::to_string(s.width) + "x" + std::to_string(s.height) + " pixels";
  if (s.width <= 0 || s.height <= 0) return claim + ", an empty image";
  if (s.width > kReadMaxDimension || s.height > kReadMaxDimension)
    return claim + ", more than the " + std::to_string(kReadMaxDimension) + "-pixel side limit";
  if (static_cast<long long>(s.width) * s.height > kReadMaxPixels)
    return claim + ", more than the " + std::to_string(kReadMaxPixels) + "-pixel limit";
  if (s.depth != 1) return "volume images (depth " + std::to_string(s.depth) + ") are not supported";
  if (s.deep) return "deep images are not supported";
  if (s.nchannels < 1) return "no channels";
  return {};
}

// Expands what was read into channels [0, n) of each RGBA texel: grey to RGB, missing alpha to 1.
void expandToRgba(std::vector<float>& rgba, int channels) {
  for (size_t i = 0; i < rgba.size(); i += 4) {
    float* p = &rgba[i];
    if (channels <= 2) {
      float a = channels == 2 ? p[1] : 1.0f;
      p[1] = p[2] = p[0];
      p[3] = a;
    } else if (channels == 3) {
      p[3] = 1.0f;
    }
  }
}

// ---- comparing ------------------------------------------------------------------------------------------

// Linear and display RGB of one image, as 3-channel float buffers.
struct Planes {
  std::vector<float> linear;
  std::vector<float> display;
};

Planes planesOf(const LoadedImage& img, const DisplaySettings& display) {
  const size_t n = size_t(img.image.width) * img.image.height;
  Planes p;
  p.linear.resize(n * 3);
  p.display.resize(n * 3);
  const double scale = std::exp2(double(display.exposureEv));
  for (size_t i = 0; i < n; ++i) {
    const float* src = &img.image.rgba[i * 4];
    if (img.isDisplay) {
      for (int c = 0; c < 3; ++c) {
        p.display[i * 3 + c] = src[c];
        p.linear[i * 3 + c] = float(srgbToLinear(src[c]));
      }
    } else {
      shading::vec3 d = shading::displayColor(shading::vec3(src[0], src[1], src[2]), scale, display.tonemap);
      for (int c = 0; c < 3; ++c) {
        p.linear[i * 3 + c] = src[c];
        p.display[i * 3 + c] = float(d[c]);
      }
    }
  }
  return p;
}

OIIO::ImageBufAlgo::CompareResults compareBuffers(std::vector<float>& a, std::vector<float>& b, int w, int h) {
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::FLOAT);
  OIIO::ImageBuf A(spec, a.data()), B(spec, b.data());
  OIIO::ROI roi = OIIO::get_roi(spec);
  roi.chbegin = 0;
  roi.chend = 3;
  // Thresholds that nothing exceeds: we want the statistics, not a pass/fail verdict.
  const float never = std::numeric_limits<float>::max();
  return OIIO::ImageBufAlgo::compare(A, B, never, never, roi);
}

}  // namespace

std::vector<unsigned char> toDisplay8(const ImageRGBA& image, const DisplaySettings& display) {
  const size_t n = size_t(image.width) * image.height;
  std::vector<unsigned char> out(n * 4);
  const double scale = std::exp2(double(display.exposureEv));
  for (size_t i = 0; i < n && i * 4 + 3 < image.rgba.size(); ++i) {
    const float* p = &image.rgba[i * 4];
    shading::vec3 d = shading::displayColor(shading::vec3(p[0], p[1], p[2]), scale, display.tonemap);
    for (int c = 0; c < 3; ++c) out[i * 4 + c] = quantize(d[c]);
    out[i * 4 + 3] = quantize(p[3]);
  }
  return out;
}

Result<bool> writeImage(const std::string& path, const ImageRGBA& image, const WriteOptions& opts) {
  const Format format = formatOf(lowerExtension(path));
  if (format == Format::Unknown) return failFor<bool>(path, "unsupported extension (use .png, .jpg, .exr or .hdr)");
  if (!validBuffer(image)) return failFor<bool>(path, "invalid image buffer");
  const fs::path dest(path);
  if (std::string err = checkDestination(dest, opts.overwrite); !err.empty()) return failFor<bool>(path, err);
  const fs::path temp = tempPathFor(dest);
  std::string err;
  try {
    err = writeEncoded(temp, encode(format, image, opts));
    if (err.empty()) err = commitTemp(temp, dest, opts.overwrite);
  } catch (const std::exception& e) { err = e.what(); }
  if (!err.empty()) {
    std::error_code ec;
    fs::remove(temp, ec);
    return failFor<bool>(path, err);
  }
  return Result<bool>::ok(true);
}

Result<LoadedImage> readImage(const std::string& path) {
  try {
    std::error_code ec;
    if (!fs::exists(path, ec)) return failFor<LoadedImage>(path, "no such file");
    if (!fs::is_regular_file(path, ec)) return failFor<LoadedImage>(path, "not a regular file");
    if (fs::file_size(path, ec) > static_cast<std::uintmax_t>(kReadMaxFileBytes))
      return failFor<LoadedImage>(path, "file larger than " + std::to_string(kReadMaxFileBytes) + " bytes");
    if (std::string bad = precheckHeader(path, HeaderLimits{kReadMaxDimension, kReadMaxPixels}); !bad.empty())
      return failFor<LoadedImage>(path, bad);
    std::string error;
    auto in = openImageInput(path, error);
    if (!in) return failFor<LoadedImage>(path, "not a readable image: " + error);
    const OIIO::ImageSpec spec = in->spec();
    if (std::string bad = checkSpec(spec); !bad.empty()) return failFor<LoadedImage>(path, bad);
    const int channels = std::min(spec.nchannels, 4);
    LoadedImage out;
    out.image.width = spec.width;
    out.image.height = spec.height;
    if (std::string bad = readImageBands(*in, channels, out.image.rgba); !bad.empty())
      return failFor<LoadedImage>(path, bad);
    expandToRgba(out.image.rgba, channels);
    out.isDisplay = !spec.format.is_floating_point();
    out.hasAlpha = spec.alpha_channel >= 0 || channels == 2 || channels == 4;
    return Result<LoadedImage>::ok(std::move(out));
  } catch (const std::bad_alloc&) {
    return failFor<LoadedImage>(path, "out of memory");
  } catch (const std::exception& e) { return failFor<LoadedImage>(path, e.what()); }
}

Result<CompareResult> compareImages(const LoadedImage& a, const LoadedImage& b, const DisplaySettings& display) {
  const ImageRGBA &ia = a.image, &ib = b.image;
  if (ia.width != ib.width || ia.height != ib.height)
    return Result<CompareResult>::fail("size mismatch " + std::to_string(ia.width) + "x" + std::to_string(ia.height) +
                                       " vs " + std::to_string(ib.width) + "x" + std::to_string(ib.height));
  if (!validBuffer(ia) || !validBuffer(ib)) return Result<CompareResult>::fail("invalid image buffer");
  Planes pa = planesOf(a, display), pb = planesOf(b, display);
  OIIO::ImageBufAlgo::CompareResults lin = compareBuffers(pa.linear, pb.linear, ia.width, ia.height);
  OIIO::ImageBufAlgo::CompareResults disp = compareBuffers(pa.display, pb.display, ia.width, ia.height);
  if (lin.error || disp.error) return Result<CompareResult>::fail("image comparison failed: " + OIIO::geterror());
  CompareResult r;
  r.width = ia.width;
  r.height = ia.height;
  r.rmseLinear = lin.rms_error;
  // OIIO's PSNR uses the larger of 1 and the image's peak value; ours is always 10 log10(1 / MSE).
  r.psnrDisplay = disp.rms_error > 0.0 ? -20.0 * std::log10(disp.rms_error) : std::numeric_limits<double>::infinity();
  r.maxDisplayError = disp.maxerror;
  const size_t n = size_t(ia.width) * ia.height;
  auto uncovered = [n](const ImageRGBA& im) {
    for (size_t i = 0; i < n; ++i)
      if (!(im.rgba[4 * i + 3] > 0.5f)) return true;
    return false;
  };
  if (a.hasAlpha && b.hasAlpha && (uncovered(ia) || uncovered(ib))) {
    double sum = 0.0;
    size_t same = 0;
    r.coverageDiffers = 0;
    for (size_t i = 0; i < n; ++i) {
      if ((ia.rgba[4 * i + 3] > 0.5f) != (ib.rgba[4 * i + 3] > 0.5f)) {
        ++r.coverageDiffers;
        continue;
      }
      ++same;
      for (int c = 0; c < 3; ++c) {
        const double d = double(pa.display[3 * i + c]) - pb.display[3 * i + c];
        sum += d * d;
      }
    }
    const double mse = same ? sum / (3.0 * double(same)) : std::nan("");
    r.psnrSameCoverage = mse > 0.0 ? -10.0 * std::log10(mse) : (mse == 0.0 ? INFINITY : mse);
  }
  return Result<CompareResult>::ok(r);
}

Result<std::vector<float>> displayErrorMap(const LoadedImage& a, const LoadedImage& b, const DisplaySettings& display) {
  const ImageRGBA &ia = a.image, &ib = b.image;
  if (ia.width != ib.width || ia.height != ib.height)
    return Result<std::vector<float>>::fail("size mismatch " + std::to_string(ia.width) + "x" +
                                            std::to_string(ia.height) + " vs " + std::to_string(ib.width) + "x" +
                                            std::to_string(ib.height));
  if (!validBuffer(ia) || !validBuffer(ib)) return Result<std::vector<float>>::fail("invalid image buffer");
  Planes pa = planesOf(a, display), pb = planesOf(b, display);
  std::vector<float> err(size_t(ia.width) * ia.height);
  for (size_t i = 0; i < err.size(); ++i) {
    double s = 0.0;
    for (int c = 0; c < 3; ++c) {
      double d = double(pa.display[i * 3 + c]) - pb.display[i * 3 + c];
      s += d * d;
    }
    err[i] = float(std::sqrt(s / 3.0));
  }
  return Result<std::vector<float>>::ok(std::move(err));
}

}  // namespace diffenv
