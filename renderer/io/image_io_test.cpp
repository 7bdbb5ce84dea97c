// image_io_test.cpp — PNG/EXR round trips, the display transform, atomic writes and image comparison.
#include "renderer/io/image_io.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "renderer/core/shading.h"
#include "renderer/core/test_files.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> listDir(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

ImageRGBA randomImage(int w, int h, unsigned seed, float maxValue) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> value(0.0f, maxValue), unit(0.0f, 1.0f);
  ImageRGBA img{w, h, std::vector<float>(size_t(w) * h * 4)};
  for (size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = (i % 4 == 3) ? unit(rng) : value(rng);
  return img;
}

ImageRGBA constantImage(int w, int h, float v) {
  ImageRGBA img{w, h, std::vector<float>(size_t(w) * h * 4, v)};
  for (size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = 1.0f;
  return img;
}

void expectOneLineNaming(const std::string& message, const std::string& path) {
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

unsigned char expected8(double c) {
  if (!(c > 0.0)) return 0;
  if (c >= 1.0) return 255;
  return static_cast<unsigned char>(std::lround(c * 255.0));
}

// ---- the display transform --------------------------------------------------------------------------

TEST(ImageIoDisplay, ToDisplay8MatchesDisplayColor) {
  ImageRGBA img = randomImage(17, 9, 1, 6.0f);
  img.rgba[0] = std::numeric_limits<float>::quiet_NaN();
  img.rgba[4] = -3.0f;
  img.rgba[7] = 1.7f;    // alpha above 1
  img.rgba[11] = -0.2f;  // alpha below 0
  for (uint32_t op : {DE_TONEMAP_ACES, DE_TONEMAP_REINHARD, DE_TONEMAP_CLAMP})
    for (float ev : {-2.0f, 0.0f, 1.5f}) {
      DisplaySettings display{ev, op};
      std::vector<unsigned char> bytes = toDisplay8(img, display);
      ASSERT_EQ(bytes.size(), img.rgba.size());
      for (size_t i = 0; i < bytes.size() / 4; ++i) {
        const float* p = &img.rgba[i * 4];
        shading::vec3 d = shading::displayColor(shading::vec3(p[0], p[1], p[2]), std::exp2(double(ev)), op);
        for (int c = 0; c < 3; ++c) ASSERT_EQ(bytes[i * 4 + c], expected8(d[c])) << "texel " << i << " op " << op;
        ASSERT_EQ(bytes[i * 4 + 3], expected8(p[3]));
      }
    }
}

TEST(ImageIoDisplay, KnownValues) {
  ImageRGBA img{4, 1, {0, 0, 0, 0, 1, 1, 1, 1, 100, 100, 100, 0.5f, 0.5f, 0.5f, 0.5f, 1}};
  std::vector<unsigned char> b = toDisplay8(img, DisplaySettings{0.0f, DE_TONEMAP_CLAMP});
  EXPECT_EQ(b[0], 0);
  EXPECT_EQ(b[3], 0);
  EXPECT_EQ(b[4], 255);
  EXPECT_EQ(b[8], 255);
  EXPECT_EQ(b[11], 128);  // 127.5 rounds up
  EXPECT_EQ(b[12], 188);  // sRGB(0.5) = 0.7354
}

// ---- round trips ------------------------------------------------------------------------------------

TEST(ImageIoRoundTrip, PngStoresToDisplay8) {
  TempDir dir;
  ImageRGBA img = randomImage(23, 11, 2, 3.0f);
  WriteOptions opts;
  opts.display = {0.5f, DE_TONEMAP_REINHARD};
  const std::string path = dir.file("shot.png");
  auto w = writeImage(path, img, opts);
  ASSERT_TRUE(w) << w.error();
  auto r = readImage(path);
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->isDisplay);
  ASSERT_EQ(r->image.width, 23);
  ASSERT_EQ(r->image.height, 11);
  std::vector<unsigned char> expected = toDisplay8(img, opts.display);
  for (size_t i = 0; i < expected.size(); ++i)
    ASSERT_EQ(std::lround(r->image.rgba[i] * 255.0f), expected[i]) << "component " << i;
}

TEST(ImageIoRoundTrip, ExrFloatIsBitExact) {
  TempDir dir;
  ImageRGBA img = randomImage(19, 7, 3, 1000.0f);
  img.rgba[0] = 1.0e6f;
  img.rgba[1] = 1.0e-30f;
  img.rgba[2] = -2.5f;
  WriteOptions opts;
  opts.exrPixel = ExrPixel::Float;
  const std::string path = dir.file("linear.exr");
  ASSERT_TRUE(writeImage(path, img, opts));
  auto r = readImage(path);
  ASSERT_TRUE(r) << r.error();
  EXPECT_FALSE(r->isDisplay);
  ASSERT_EQ(r->image.rgba.size(), img.rgba.size());
  EXPECT_EQ(std::memcmp(r->image.rgba.data(), img.rgba.data(), img.rgba.size() * sizeof(float)), 0);
}

TEST(ImageIoRoundTrip, ExrHalfIsExactForHalfValuesAndClampsOverflow) {
  TempDir dir;
  ImageRGBA img{8, 4, std::vector<float>(8 * 4 * 4)};
  for (size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = float(i) * 0.25f;  // exact in half
  img.rgba[5] = 60000.0f;                                                       // so is this
  img.rgba[6] = 1.0f / 1024.0f;
  img.rgba[0] = 1.0e5f;
  img.rgba[1] = std::numeric_limits<float>::infinity();
  img.rgba[2] = -1.0e6f;
  const std::string path = dir.file("half.exr");
  ASSERT_TRUE(writeImage(path, img));  // Half is the default
  auto r = readImage(path);
  ASSERT_TRUE(r) << r.error();
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  ASSERT_TRUE(in);
  EXPECT_EQ(in->spec().format, OIIO::TypeDesc::HALF);
  EXPECT_EQ(in->spec().nchannels, 4);
  in.reset();
  EXPECT_EQ(r->image.rgba[0], 65504.0f);
  EXPECT_EQ(r->image.rgba[1], 65504.0f);
  EXPECT_EQ(r->image.rgba[2], -65504.0f);
  for (size_t i = 3; i < img.rgba.size(); ++i) ASSERT_EQ(r->image.rgba[i], img.rgba[i]) << "component " << i;
}

TEST(ImageIoRoundTrip, HdrAndJpegAreWritable) {
  TempDir dir;
  ImageRGBA img = randomImage(16, 8, 4, 50.0f);
  ASSERT_TRUE(writeImage(dir.file("a.hdr"), img));
  auto hdr = readImage(dir.file("a.hdr"));
  ASSERT_TRUE(hdr) << hdr.error();
  EXPECT_FALSE(hdr->isDisplay);
  for (size_t i = 0; i < img.rgba.size(); ++i) {
    if (i % 4 == 3) {
      EXPECT_EQ(hdr->image.rgba[i], 1.0f);
    } else {
      EXPECT_NEAR(hdr->image.rgba[i], img.rgba[i], 50.0f / 128.0f);  // RGBE: 8-bit mantissa per pixel
    }
  }
  ASSERT_TRUE(writeImage(dir.file("a.JPG"), img));  // extension case does not matter
  auto jpg = readImage(dir.file("a.JPG"));
  ASSERT_TRUE(jpg) << jpg.error();
  EXPECT_TRUE(jpg->isDisplay);
}

TEST(ImageIoRoundTrip, GreyFilesExpandToRgba) {
  TempDir dir;
  const std::string path = dir.file("grey.png");
  {
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out);
    ASSERT_TRUE(out->open(path, OIIO::ImageSpec(2, 1, 2, OIIO::TypeDesc::UINT8)));
    const unsigned char px[4] = {51, 255, 102, 0};
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px));
    ASSERT_TRUE(out->close());
  }
  auto r = readImage(path);
  ASSERT_TRUE(r) << r.error();
  const std::vector<float> expected = {0.2f, 0.2f, 0.2f, 1.0f, 0.4f, 0.4f, 0.4f, 0.0f};
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_FLOAT_EQ(r->image.rgba[i], expected[i]);
}

// ---- atomic writes ----------------------------------------------------------------------------------

TEST(ImageIoWrite, LeavesNoTemporaryFiles) {
  TempDir dir;
  ImageRGBA img = randomImage(8, 8, 5, 2.0f);
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(writeImage(dir.file("a.png"), img));
    ASSERT_TRUE(writeImage(dir.file("b.exr"), img));
  }
  EXPECT_EQ(listDir(dir.path()), (std::vector<std::string>{"a.png", "b.exr"}));
}

TEST(ImageIoWrite, MissingDirectoryFailsWithMessage) {
  TempDir dir;
  const std::string path = dir.file("no/such/dir/shot.png");
  auto w = writeImage(path, randomImage(4, 4, 6, 1.0f));
  ASSERT_FALSE(w);
  expectOneLineNaming(w.error(), path);
  EXPECT_NE(w.error().find("does not exist"), std::string::npos) << w.error();
  EXPECT_TRUE(listDir(dir.path()).empty());
}

TEST(ImageIoWrite, FailureKeepsTheExistingFile) {
  TempDir dir;
  const std::string path = dir.file("keep.png");
  writeBytes(path, "precious");
  ImageRGBA broken{4, 4, std::vector<float>(7)};  // wrong buffer size
  auto w = writeImage(path, broken);
  ASSERT_FALSE(w);
  expectOneLineNaming(w.error(), path);
  EXPECT_EQ(readBytes(path), "precious");
  auto u = writeImage(dir.file("keep.xyz"), randomImage(4, 4, 7, 1.0f));
  ASSERT_FALSE(u);
  EXPECT_NE(u.error().find("extension"), std::string::npos) << u.error();
  EXPECT_EQ(listDir(dir.path()), (std::vector<std::string>{"keep.png"}));
}

TEST(ImageIoWrite, OverwriteFalseRefusesExisting) {
  TempDir dir;
  const std::string path = dir.file("exists.exr");
  writeBytes(path, "old");
  WriteOptions opts;
  opts.overwrite = false;
  auto w = writeImage(path, randomImage(4, 4, 8, 1.0f), opts);
  ASSERT_FALSE(w);
  expectOneLineNaming(w.error(), path);
  EXPECT_NE(w.error().find("exists"), std::string::npos) << w.error();
  EXPECT_EQ(readBytes(path), "old");
  ASSERT_TRUE(writeImage(dir.file("fresh.exr"), randomImage(4, 4, 8, 1.0f), opts));
  EXPECT_EQ(listDir(dir.path()), (std::vector<std::string>{"exists.exr", "fresh.exr"}));
  opts.overwrite = true;
  ASSERT_TRUE(writeImage(path, randomImage(4, 4, 8, 1.0f), opts));
  EXPECT_NE(readBytes(path), "old");
}

TEST(ImageIoWrite, UnwritableDirectoryFails) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
  TempDir dir;
  fs::create_directory(dir.path() / "ro");
  fs::permissions(dir.path() / "ro", fs::perms::owner_read | fs::perms::owner_exec);
  const std::string path = dir.file("ro/shot.png");
  auto w = writeImage(path, randomImage(4, 4, 9, 1.0f));
  fs::permissions(dir.path() / "ro", fs::perms::owner_all);
  ASSERT_FALSE(w);
  expectOneLineNaming(w.error(), path);
}

// ---- reading bad files ------------------------------------------------------------------------------

TEST(ImageIoRead, RefusesBadFilesWithOneLine) {
  TempDir dir;
  writeBytes(dir.file("text.png"), "this is not an image\n");
  writeBytes(dir.file("empty.exr"), "");
  for (const std::string& path :
       {dir.file("missing.png"), dir.file("text.png"), dir.file("empty.exr"), dir.path().string()}) {
    auto r = readImage(path);
    ASSERT_FALSE(r) << path;
    expectOneLineNaming(r.error(), path);
  }
  const fs::path bad = fs::path(DIFFENV_TEST_DATA_DIR) / "bad/hdr";
  if (!fs::is_directory(bad)) return;
  for (const auto& e : fs::directory_iterator(bad)) {
    auto r = readImage(e.path().string());
    ASSERT_FALSE(r) << e.path();
    expectOneLineNaming(r.error(), e.path().string());
  }
}

// ---- comparison -------------------------------------------------------------------------------------

LoadedImage displayImage(int w, int h, float v) { return LoadedImage{constantImage(w, h, v), true}; }

TEST(ImageIoCompare, IdenticalImages) {
  LoadedImage a{randomImage(9, 5, 10, 4.0f), false};
  auto c = compareImages(a, a);
  ASSERT_TRUE(c) << c.error();
  EXPECT_EQ(c->rmseLinear, 0.0);
  EXPECT_EQ(c->maxDisplayError, 0.0);
  EXPECT_TRUE(std::isinf(c->psnrDisplay) && c->psnrDisplay > 0);
  EXPECT_EQ(c->width, 9);
  EXPECT_EQ(c->height, 5);
}

TEST(ImageIoCompare, ConstantDisplayOffsetIs20dB) {
  auto c = compareImages(displayImage(8, 6, 0.3f), displayImage(8, 6, 0.4f));
  ASSERT_TRUE(c) << c.error();
  EXPECT_NEAR(c->psnrDisplay, 20.0, 1e-4);
  EXPECT_NEAR(c->maxDisplayError, 0.1, 1e-6);
  auto eotf = [](double v) { return std::pow((v + 0.055) / 1.055, 2.4); };
  EXPECT_NEAR(c->rmseLinear, eotf(0.4) - eotf(0.3), 1e-6);
}

TEST(ImageIoCompare, Psnr10Log10OfInverseMseEvenAboveOne) {
  // One display value far off: OIIO would take the peak as 1.5; we keep the peak at 1.
  LoadedImage a = displayImage(4, 4, 0.5f), b = displayImage(4, 4, 0.5f);
  b.image.rgba[0] = 1.5f;
  auto c = compareImages(a, b);
  ASSERT_TRUE(c) << c.error();
  const double mse = 1.0 / (16 * 3);
  EXPECT_NEAR(c->psnrDisplay, 10.0 * std::log10(1.0 / mse), 1e-4);
}

TEST(ImageIoCompare, FloatImagesUseTheDisplayTransform) {
  LoadedImage a{randomImage(6, 4, 11, 3.0f), false}, b{randomImage(6, 4, 12, 3.0f), false};
  DisplaySettings display{1.0f, DE_TONEMAP_ACES};
  auto c = compareImages(a, b, display);
  ASSERT_TRUE(c) << c.error();
  double se = 0, seLinear = 0, maxErr = 0;
  for (size_t i = 0; i < 24; ++i) {
    const float *p = &a.image.rgba[i * 4], *q = &b.image.rgba[i * 4];
    shading::vec3 da = shading::displayColor(shading::vec3(p[0], p[1], p[2]), 2.0, display.tonemap);
    shading::vec3 db = shading::displayColor(shading::vec3(q[0], q[1], q[2]), 2.0, display.tonemap);
    for (int k = 0; k < 3; ++k) {
      double d = float(da[k]) - float(db[k]);
      se += d * d;
      maxErr = std::max(maxErr, std::abs(d));
      seLinear += double(p[k] - q[k]) * (p[k] - q[k]);
    }
  }
  EXPECT_NEAR(c->psnrDisplay, 10.0 * std::log10(72.0 / se), 1e-3);
  EXPECT_NEAR(c->rmseLinear, std::sqrt(seLinear / 72.0), 1e-5);
  EXPECT_NEAR(c->maxDisplayError, maxErr, 1e-6);
}

TEST(ImageIoCompare, CoverageThatDiffersIsCountedAndLeftOutOfItsPsnr) {
  // Two images with alpha: a silhouette pixel covered in one only (model against background) dominates
  // the whole image's PSNR; the PSNR over the pixels covered alike is that of the rest.
  ImageRGBA a = constantImage(10, 10, 0.5f), b = a;
  for (size_t i = 0; i < 100; ++i) a.rgba[4 * i + 3] = b.rgba[4 * i + 3] = i < 50 ? 1.0f : 0.0f;
  b.rgba[4 * 3 + 0] += 0.01f;                             // a covered pixel, a little off
  b.rgba[4 * 77 + 3] = 1.0f, b.rgba[4 * 77 + 0] = 40.0f;  // covered in b only, bright
  a.rgba[4 * 20 + 3] = 0.0f;                              // covered in b only, same colour
  auto c = compareImages(LoadedImage{a, false, true}, LoadedImage{b, false, true});
  ASSERT_TRUE(c) << c.error();
  EXPECT_EQ(c->coverageDiffers, 2);
  EXPECT_GT(c->psnrSameCoverage, c->psnrDisplay + 20.0);
  b.rgba[4 * 3 + 0] = a.rgba[4 * 3 + 0];
  c = compareImages(LoadedImage{a, false, true}, LoadedImage{b, false, true});
  EXPECT_TRUE(std::isinf(c->psnrSameCoverage));
  EXPECT_TRUE(std::isfinite(c->psnrDisplay));
  // Without alpha on both sides, or covered everywhere in both, there are no coverage figures.
  c = compareImages(LoadedImage{a, false, false}, LoadedImage{b, false, true});
  EXPECT_EQ(c->coverageDiffers, -1);
  ImageRGBA full = constantImage(10, 10, 0.5f);
  c = compareImages(LoadedImage{full, false, true}, LoadedImage{full, false, true});
  EXPECT_EQ(c->coverageDiffers, -1);
}

TEST(ImageIoCompare, FilesKnowTheirAlpha) {
  TempDir dir;
  ImageRGBA img = randomImage(5, 4, 1, 2.0f);
  ASSERT_TRUE(writeImage(dir.file("a.exr"), img));
  ASSERT_TRUE(writeImage(dir.file("a.png"), img));
  auto exr = readImage(dir.file("a.exr")), png = readImage(dir.file("a.png"));
  ASSERT_TRUE(exr && png);
  EXPECT_TRUE(exr->hasAlpha);
  EXPECT_TRUE(png->hasAlpha);
  ImageRGBA grey = constantImage(3, 3, 0.5f);
  WriteOptions o;
  ASSERT_TRUE(writeImage(dir.file("g.jpg"), grey, o));
  auto jpg = readImage(dir.file("g.jpg"));
  ASSERT_TRUE(jpg) << jpg.error();
  EXPECT_FALSE(jpg->hasAlpha);
}

TEST(ImageIoCompare, SizeMismatchFails) {
  auto c = compareImages(displayImage(4, 4, 0.1f), displayImage(4, 5, 0.1f));
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().find("size mismatch 4x4 vs 4x5"), std::string::npos) << c.error();
}

}  // namespace
}  // namespace diffenv
