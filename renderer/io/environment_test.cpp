// environment_test.cpp — loading, sanitising and refusing HDR environments; the built-in sky; installed HDRIs.
#include "renderer/io/environment.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include "renderer/core/shading.h"
#include "renderer/core/test_files.h"
#include "renderer/io/hdr_header.h"
#include "renderer/io/image_io.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const fs::path kAssets = DIFFENV_ASSET_DIR;    // the HDRIs that ship
const fs::path kData = DIFFENV_TEST_DATA_DIR;  // bad and hard inputs (tests/data)

// Sets an environment variable for the lifetime of the object, then restores it.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

// Writes a small image straight through OIIO: `channels` channels of a smooth pattern.
void writeTestImage(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type,
                    const std::string& compression = "") {
  std::vector<float> px(size_t(w) * h * channels);
  for (size_t i = 0; i < px.size(); ++i) px[i] = 0.05f + float((i * 37) % 101) / 20.0f;
  OIIO::ImageSpec spec(w, h, channels, type);
  if (!compression.empty()) spec.attribute("compression", compression);
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

void expectOneLineNaming(const std::string& message, const std::string& path) {
  EXPECT_EQ(message.rfind(path + ": ", 0), 0u) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// What every loaded environment must be: sized, finite, non-negative, alpha 1, with a full mip chain.
void expectClean(const Environment& env) {
  ASSERT_FALSE(env.levels.empty());
  const EnvLevel& l0 = env.levels[0];
  ASSERT_GT(l0.width, 0);
  ASSERT_GT(l0.height, 0);
  ASSERT_EQ(l0.rgba.size(), size_t(l0.width) * l0.height * 4);
  for (size_t i = 0; i < l0.rgba.size(); ++i) {
    const float v = l0.rgba[i];
    ASSERT_TRUE(std::isfinite(v) && v >= 0.0f && v <= kMaxRadiance && !std::signbit(v))
        << "component " << i << " = " << v;
    if (i % 4 == 3) { ASSERT_EQ(v, 1.0f); }
  }
  EXPECT_EQ(env.levels.back().width, 1);
  EXPECT_EQ(env.levels.back().height, 1);
}

double luminance(const float* p) { return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]; }

// ---- sanitising ---------------------------------------------------------------------------------------

TEST(EnvSanitize, ReplacesAndCountsTexels) {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  EnvLevel level{4, 2, {nan, nan, 1, 0.3f, inf,   2, -inf, 7, -1,  -2, 3,   1, 7e4f, 5,    6,    1,
                        1,   2,   3, nan,  -0.0f, 0, 0,    1, nan, -1, inf, 1, 0.5f, 0.5f, 0.5f, 1}};
  SanitizeReport report;
  report.nanTexels = 99;  // overwritten, not accumulated
  sanitizeLevel(level, report);
  EXPECT_EQ(report.nanTexels, 2);       // texels 0 and 6: counted once each, though texel 0 has two
  EXPECT_EQ(report.infTexels, 2);       // texel 1 (+Inf and -Inf) and texel 6
  EXPECT_EQ(report.negativeTexels, 2);  // texel 2 and texel 6
  EXPECT_EQ(report.clampedTexels, 1);   // texel 3
  EXPECT_EQ(report.maxValue, kMaxRadiance);
  const std::vector<float> expected = {
      0, 0, 1, 1, kMaxRadiance, 2, 0,    1,    0,    0, 3, 1, kMaxRadiance, 5, 6, 1, 1, 2, 3, 1, 0, 0,
      0, 1, 0, 0, kMaxRadiance, 1, 0.5f, 0.5f, 0.5f, 1};
  for (size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(level.rgba[i], expected[i]) << "component " << i;
    EXPECT_FALSE(std::signbit(level.rgba[i])) << "component " << i;
  }
}

// ---- loading real files -------------------------------------------------------------------------------

// The shipped HDRIs (assets/hdri, 1024x512 .exr) and the small real-world .hdr copies in tests/data/hdri.
TEST(EnvLoad, ShippedHdrisLoad) {
  struct Dir {
    fs::path path;
    int minCount;
  };
  int total = 0;
  for (const Dir& d : {Dir{kAssets / "hdri", 6}, Dir{kData / "hdri", 2}}) {
    ASSERT_TRUE(fs::is_directory(d.path)) << d.path;
    int count = 0;
    for (const auto& e : fs::directory_iterator(d.path)) {
      const std::string ext = e.path().extension().string();
      if (ext != ".exr" && ext != ".hdr") continue;
      auto env = loadEnvironment(e.path().string());
      ASSERT_TRUE(env) << env.error();
      SCOPED_TRACE(e.path().string());
      expectClean(*env);
      EXPECT_EQ(env->name, e.path().filename().string());
      const int w = env->levels[0].width, h = env->levels[0].height;
      EXPECT_EQ(w, 2 * h);
      EXPECT_GE(w, 256);
      EXPECT_EQ(env->levels.size(), size_t(std::bit_width(unsigned(w))));  // down to 1 texel wide
      EXPECT_EQ(env->report.nanTexels, 0);
      EXPECT_GT(env->report.maxValue, 1.0f);
      ++count;
    }
    EXPECT_GE(count, d.minCount) << d.path;
    total += count;
  }
  EXPECT_GE(total, 8);
}

TEST(EnvLoad, NanInfNegativeAreCountedExactly) {
  const std::string path = (kData / "hard/nan-inf-negative.exr").string();
  ASSERT_TRUE(fs::exists(path)) << path;
  auto env = loadEnvironment(path);
  ASSERT_TRUE(env) << env.error();
  expectClean(*env);
  EXPECT_EQ(env->levels[0].width, 64);
  EXPECT_EQ(env->levels[0].height, 32);
  EXPECT_EQ(env->report.nanTexels, 1);
  EXPECT_EQ(env->report.infTexels, 1);
  EXPECT_EQ(env->report.negativeTexels, 1);
  EXPECT_EQ(env->report.clampedTexels, 0);        // the 6e4 sun is below kMaxRadiance
  EXPECT_EQ(env->report.maxValue, kMaxRadiance);  // where +Inf was
  int suns = 0;
  for (size_t i = 0; i < env->levels[0].rgba.size(); i += 4)
    suns += env->levels[0].rgba[i] > 5.0e4f && env->levels[0].rgba[i] < kMaxRadiance;
  EXPECT_EQ(suns, 1);
}

TEST(EnvLoad, BadHdrFilesFailWithOneLine) {
  const fs::path dir = kData / "bad/hdr";
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  int count = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string path = e.path().string();
    auto start = Clock::now();
    auto env = loadEnvironment(path);
    ASSERT_FALSE(env) << path;
    expectOneLineNaming(env.error(), path);
    EXPECT_LT(Clock::now() - start, std::chrono::seconds(2)) << path;
    ++count;
  }
  EXPECT_GE(count, 8);
}

TEST(EnvLoad, BadHdrMessagesNameTheCause) {
  const fs::path dir = kData / "bad/hdr";
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  const std::pair<const char*, const char*> cases[] = {
      {"huge-resolution.hdr", "header claims 8888888x4 pixels, more than the 16384-pixel limit per side"},
      {"huge-area.hdr", "header claims 60000x60000 pixels"},
      {"zero-size.hdr", "header claims 0x0 pixels"},
      {"empty.hdr", "empty file"},
      {"truncated.hdr", "scanline"},
      {"rle-overflow.hdr", "bad scanline"},
  };
  for (const auto& [name, cause] : cases) {
    const std::string path = (dir / name).string();
    auto env = loadEnvironment(path);
    ASSERT_FALSE(env) << path;
    EXPECT_NE(env.error().find(cause), std::string::npos) << env.error();
  }
}

TEST(EnvLoad, LimitsAreCheckedBeforeReading) {
  TempDir dir;
  const std::string path = dir.file("small.exr");
  writeTestImage(path, 64, 32, 3, OIIO::TypeDesc::HALF);
  EnvLimits limits;
  limits.maxPixels = 64 * 32 - 1;
  auto a = loadEnvironment(path, limits);
  ASSERT_FALSE(a);
  EXPECT_NE(a.error().find("header claims 64x32 pixels, more than the 2047-pixel limit"), std::string::npos)
      << a.error();
  limits = {};
  limits.maxDimension = 63;
  auto b = loadEnvironment(path, limits);
  ASSERT_FALSE(b);
  EXPECT_NE(b.error().find("63-pixel limit per side"), std::string::npos) << b.error();
  limits = {};
  limits.maxFileBytes = 100;
  auto c = loadEnvironment(path, limits);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().find("100-byte limit"), std::string::npos) << c.error();
  EXPECT_TRUE(loadEnvironment(path));
}

TEST(EnvLoad, TinyRadianceFileClaimingABigImageIsRefusedEarly) {
  TempDir dir;
  const std::string path = dir.file("claims.hdr");
  writeBytes(path, "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 8000 +X 8000\n" + std::string(64, '\0'));
  auto env = loadEnvironment(path);
  ASSERT_FALSE(env);
  EXPECT_NE(env.error().find("header claims 8000x8000 pixels, but the"), std::string::npos) << env.error();
}

TEST(EnvLoad, MissingFilesAndDirectoriesFail) {
  TempDir dir;
  for (const std::string& path : {dir.file("missing.exr"), dir.path().string(), std::string("")}) {
    auto env = loadEnvironment(path);
    ASSERT_FALSE(env);
    expectOneLineNaming(env.error(), path);
  }
  ::mkfifo(dir.file("fifo.hdr").c_str(), 0600);  // would block a plain open()
  auto fifo = loadEnvironment(dir.file("fifo.hdr"));
  ASSERT_FALSE(fifo);
  EXPECT_NE(fifo.error().find("not a regular file"), std::string::npos) << fifo.error();
}

TEST(EnvLoad, ChannelLayouts) {
  TempDir dir;
  for (int channels : {1, 2, 3, 4, 5}) {
    const std::string path = dir.file("c" + std::to_string(channels) + ".exr");
    writeTestImage(path, 8, 4, channels, OIIO::TypeDesc::FLOAT);
    auto env = loadEnvironment(path);
    ASSERT_TRUE(env) << env.error();
    expectClean(*env);
    const std::vector<float>& t = env->levels[0].rgba;
    for (size_t i = 0; i < 32; ++i) {
      const size_t src = i * channels;  // the pattern's index of this texel's first channel
      const float first = 0.05f + float((src * 37) % 101) / 20.0f;
      EXPECT_FLOAT_EQ(t[i * 4], first);
      if (channels < 3) {
        EXPECT_EQ(t[i * 4 + 1], t[i * 4]);
        EXPECT_EQ(t[i * 4 + 2], t[i * 4]);
      } else {
        EXPECT_FLOAT_EQ(t[i * 4 + 2], 0.05f + float(((src + 2) * 37) % 101) / 20.0f);
      }
    }
  }
}

// ---- our own header check (renderer/io/hdr_header.h) ------------------------------------------------------------------

std::string radiance(const std::string& resolution, size_t dataBytes = 4096) {
  return "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + resolution + "\n" + std::string(dataBytes, '\x01');
}

std::string precheckBytes(const TempDir& dir, const std::string& name, const std::string& bytes,
                          HeaderInfo* info = nullptr, const HeaderLimits& limits = {}) {
  writeBytes(dir.file(name), bytes);
  return precheckHeader(dir.file(name), limits, info);
}

TEST(EnvHeader, RadianceResolutionLines) {
  TempDir dir;
  HeaderInfo info;
  EXPECT_EQ(precheckBytes(dir, "a.hdr", radiance("-Y 4 +X 8"), &info), "");
  EXPECT_EQ(info.format, HeaderInfo::Format::Radiance);
  EXPECT_EQ(info.width, 8);
  EXPECT_EQ(info.height, 4);
  EXPECT_EQ(precheckBytes(dir, "b.hdr", radiance("+X 8 -Y 4  "), &info), "");  // column-major, trailing blanks
  EXPECT_EQ(info.width, 8);
  EXPECT_EQ(info.height, 4);
  for (const char* bad : {"-Y 4", "-Y 4 +Y 8", "-Y abc +X 4", "-Y 4 +X 8 junk", "Y 4 X 8", "-Y +X 8", ""}) {
    std::string err = precheckBytes(dir, "c.hdr", radiance(bad));
    EXPECT_NE(err.find("resolution line"), std::string::npos) << bad << " -> " << err;
  }
  std::string huge = precheckBytes(dir, "d.hdr", radiance("-Y 99999999999999999999999999 +X 4"));
  EXPECT_NE(huge.find("header claims 4x1000000000000000000 pixels, more than"), std::string::npos) << huge;
  std::string area = precheckBytes(dir, "e.hdr", radiance("-Y 9000 +X 9000"));
  EXPECT_NE(area.find("header claims 9000x9000 pixels, more than the 67108864-pixel limit"), std::string::npos) << area;
  std::string tiny = precheckBytes(dir, "f.hdr", radiance("-Y 1000 +X 1000", 100));
  EXPECT_NE(tiny.find("cannot hold them"), std::string::npos) << tiny;
  std::string endless = precheckBytes(dir, "g.hdr", "#?RADIANCE\n" + std::string(70000, 'x'));
  EXPECT_NE(endless.find("longer than 64 KB"), std::string::npos) << endless;
  EXPECT_EQ(precheckBytes(dir, "h.png", "\x89PNG\r\n\x1a\n", &info), "");  // not ours to judge
  EXPECT_EQ(info.format, HeaderInfo::Format::Other);
}

// Overwrites `n` bytes at the value (or, with sizeField, the size field) of the named EXR attribute.
void patchExrAttribute(std::string& bytes, const std::string& nameAndType, const std::string& value,
                       bool sizeField = false) {
  size_t at = bytes.find(nameAndType);
  ASSERT_NE(at, std::string::npos) << nameAndType;
  at += nameAndType.size() + (sizeField ? 0 : 4);
  bytes.replace(at, value.size(), value);
}

std::string le32(std::int32_t v) {
  std::string s(4, '\0');
  for (int i = 0; i < 4; ++i) s[i] = char((std::uint32_t(v) >> (8 * i)) & 0xff);
  return s;
}

TEST(EnvHeader, OpenExrClaims) {
  TempDir dir;
  writeTestImage(dir.file("scan.exr"), 24, 12, 3, OIIO::TypeDesc::HALF, "zip");
  const std::string scan = readBytes(dir.file("scan.exr"));
  HeaderInfo info;
  EXPECT_EQ(precheckBytes(dir, "ok.exr", scan, &info), "");
  EXPECT_EQ(info.format, HeaderInfo::Format::OpenExr);
  EXPECT_EQ(info.width, 24);
  EXPECT_EQ(info.height, 12);

  const std::string window = std::string("dataWindow\0box2i\0", 17);
  std::string big = scan;
  patchExrAttribute(big, window, le32(0) + le32(0) + le32(99999) + le32(11));
  EXPECT_NE(precheckBytes(dir, "big.exr", big).find("header claims 100000x12 pixels"), std::string::npos);
  std::string inverted = scan;
  patchExrAttribute(inverted, window, le32(0) + le32(0) + le32(23) + le32(-5));
  EXPECT_NE(precheckBytes(dir, "inv.exr", inverted).find("an empty image"), std::string::npos);
  std::string tall = scan;  // within the limits, but far too short for the offsets of 1024 16-line chunks
  patchExrAttribute(tall, window, le32(0) + le32(0) + le32(3) + le32(16383));
  EXPECT_NE(precheckBytes(dir, "tall.exr", tall).find("chunk table needs 8192 bytes"), std::string::npos);

  std::string attr = scan;  // a size field of 1.5 GB: OpenEXR would allocate it inside open()
  patchExrAttribute(attr, window, le32(1500000000), true);
  std::string err = precheckBytes(dir, "attr.exr", attr);
  EXPECT_NE(err.find("OpenEXR attribute \"dataWindow\" claims 1500000000 bytes, more than the file holds"),
            std::string::npos)
      << err;

  std::string deep = scan;
  deep[5] = char(deep[5] | 0x08);  // version flag 0x800
  EXPECT_NE(precheckBytes(dir, "deep.exr", deep).find("deep"), std::string::npos);
  std::string v3 = scan;
  v3[4] = 3;
  EXPECT_NE(precheckBytes(dir, "v3.exr", v3).find("unsupported OpenEXR version 3"), std::string::npos);
  EXPECT_NE(precheckBytes(dir, "cut.exr", scan.substr(0, 12)).find("truncated"), std::string::npos);
  EXPECT_NE(precheckBytes(dir, "cut.exr", scan.substr(0, 40)).find("more than the file holds"), std::string::npos);
}

TEST(EnvHeader, OpenExrTiles) {
  TempDir dir;
  const std::string path = dir.file("tiled.exr");
  {
    OIIO::ImageSpec spec(24, 12, 3, OIIO::TypeDesc::HALF);
    spec.tile_width = spec.tile_height = 16;
    std::vector<float> px(24 * 12 * 3, 0.5f);
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, px.data()) && out->close());
  }
  const std::string tiled = readBytes(path);
  EXPECT_EQ(precheckBytes(dir, "ok.exr", tiled), "");
  EXPECT_TRUE(loadEnvironment(path));
  std::string wide = tiled;  // 16M-pixel-wide tiles: OIIO would allocate 3 GB for one tile
  patchExrAttribute(wide, std::string("tiles\0tiledesc\0", 15), le32(16187408));
  std::string err = precheckBytes(dir, "wide.exr", wide);
  EXPECT_NE(err.find("OpenEXR tiles of 16187408x16 pixels are implausible for a 24x12 image"), std::string::npos)
      << err;
  auto env = loadEnvironment(dir.file("wide.exr"));
  ASSERT_FALSE(env);
  EXPECT_NE(env.error().find("implausible"), std::string::npos) << env.error();
}

// ---- a malformed corpus of our own --------------------------------------------------------------------

// Loads `bytes` as `path`: it must either load clean or fail with one line naming the file.
void expectLoadsCleanOrFails(const std::string& path, const std::string& bytes, int& loaded, int& failed) {
  writeBytes(path, bytes);
  auto env = loadEnvironment(path);
  if (env) {
    expectClean(*env);
    ++loaded;
  } else {
    expectOneLineNaming(env.error(), path);
    ++failed;
  }
}

std::vector<std::string> validSmallFiles(const TempDir& dir) {
  ImageRGBA img{32, 16, std::vector<float>(32 * 16 * 4)};
  for (size_t i = 0; i < img.rgba.size(); ++i) img.rgba[i] = (i % 4 == 3) ? 1.0f : 0.1f + float((i * 13) % 29) * 0.7f;
  std::vector<std::string> paths = {dir.file("valid.hdr"), dir.file("valid-half.exr")};
  EXPECT_TRUE(writeImage(paths[0], img));
  EXPECT_TRUE(writeImage(paths[1], img));
  paths.push_back(dir.file("valid-float.exr"));
  writeTestImage(paths.back(), 24, 12, 3, OIIO::TypeDesc::FLOAT, "piz");
  paths.push_back(dir.file("valid-rle.exr"));
  writeTestImage(paths.back(), 24, 12, 4, OIIO::TypeDesc::HALF, "rle");
  for (const std::string& p : paths) EXPECT_TRUE(loadEnvironment(p)) << p;
  return paths;
}

TEST(EnvFuzz, TruncationsLoadCleanOrFail) {
  TempDir dir;
  for (const std::string& valid : validSmallFiles(dir)) {
    const std::string bytes = readBytes(valid);
    ASSERT_LT(bytes.size(), 20000u);
    const std::string path = dir.file("cut" + fs::path(valid).extension().string());
    int loaded = 0, failed = 0;
    for (size_t len = 0; len < bytes.size(); ++len) {
      SCOPED_TRACE(valid + " cut to " + std::to_string(len));
      expectLoadsCleanOrFails(path, bytes.substr(0, len), loaded, failed);
      if (HasFatalFailure()) return;
    }
    // Every byte of these files is needed: a cut file is never a partial image.
    EXPECT_EQ(loaded, 0) << valid;
    EXPECT_EQ(failed, int(bytes.size())) << valid;
  }
}

TEST(EnvFuzz, BitFlipsLoadCleanOrFail) {
  TempDir dir;
  std::mt19937 rng(20240613);
  for (const std::string& valid : validSmallFiles(dir)) {
    const std::string bytes = readBytes(valid);
    const std::string path = dir.file("flip" + fs::path(valid).extension().string());
    int loaded = 0, failed = 0;
    for (int variant = 0; variant < 400; ++variant) {
      std::string mutated = bytes;
      const int edits = 1 + int(rng() % 4);
      for (int e = 0; e < edits; ++e) {
        // Mostly the first bytes (headers, offset tables), sometimes anywhere.
        size_t at = (rng() % 2) ? rng() % std::min<size_t>(mutated.size(), 400) : rng() % mutated.size();
        if (rng() % 3) mutated[at] = char(mutated[at] ^ (1 << (rng() % 8)));
        else mutated[at] = char(rng());
      }
      SCOPED_TRACE(valid + " variant " + std::to_string(variant));
      expectLoadsCleanOrFails(path, mutated, loaded, failed);
      if (HasFatalFailure()) return;
    }
    EXPECT_EQ(loaded + failed, 400);
    std::printf("[ info     ] %s: %d bit-flipped variants loaded clean, %d refused\n", valid.c_str(), loaded, failed);
  }
}

// ---- the built-in environment ---------------------------------------------------------------------------

const Environment& builtin() {
  static const Environment env = makeBuiltinEnvironment(1024);
  return env;
}

const float* texel(const EnvLevel& l, int x, int y) { return &l.rgba[(size_t(y) * l.width + x) * 4]; }

// The texel whose centre is nearest to azimuth `az`, elevation `el` (degrees) under kernel.glsl's mapping.
const float* texelAt(const EnvLevel& l, double az, double el) {
  int x = int(std::floor((az / 360.0 + 0.5) * l.width));
  int y = int(std::floor((90.0 - el) / 180.0 * l.height));
  return texel(l, std::clamp(x, 0, l.width - 1), std::clamp(y, 0, l.height - 1));
}

TEST(EnvBuiltin, SizeNameAndChain) {
  const Environment& env = builtin();
  EXPECT_EQ(env.name, "builtin");
  EXPECT_EQ(env.levels[0].width, 1024);
  EXPECT_EQ(env.levels[0].height, 512);
  EXPECT_EQ(env.levels.size(), 11u);
  EXPECT_EQ(env.report.nanTexels + env.report.infTexels + env.report.negativeTexels + env.report.clampedTexels, 0);
  expectClean(env);
  Environment small = makeBuiltinEnvironment(64);
  EXPECT_EQ(small.levels[0].width, 64);
  EXPECT_EQ(small.levels[0].height, 32);
  expectClean(small);
}

TEST(EnvBuiltin, IsDeterministic) {
  Environment again = makeBuiltinEnvironment(1024);
  ASSERT_EQ(again.levels.size(), builtin().levels.size());
  for (size_t l = 0; l < again.levels.size(); ++l)
    EXPECT_EQ(
        std::memcmp(again.levels[l].rgba.data(), builtin().levels[l].rgba.data(), again.levels[l].rgba.size() * 4), 0);
}

TEST(EnvBuiltin, SunIsTheBrightestTexelAtThirtyFiveDegrees) {
  const EnvLevel& l = builtin().levels[0];
  int best = 0;
  for (int i = 1; i < l.width * l.height; ++i)
    if (luminance(&l.rgba[i * 4]) > luminance(&l.rgba[best * 4])) best = i;
  const float* sun = &l.rgba[best * 4];
  EXPECT_GT(sun[0], 30.0f);
  EXPECT_GE(sun[0], sun[2]);  // warm white
  EXPECT_EQ(builtin().report.maxValue, sun[0]);
  shading::vec3 d =
      shading::latLongToDir(shading::vec2((best % l.width + 0.5) / l.width, (best / l.width + 0.5) / l.height));
  EXPECT_NEAR(std::asin(d.y) * 180.0 / M_PI, 35.0, 1.5);
  // The disc has a ~2.5 degree radius: bright 2 degrees away from the centre, sky 3.5 degrees away.
  const double el = std::asin(d.y) * 180.0 / M_PI, az = std::atan2(d.x, -d.z) * 180.0 / M_PI;
  EXPECT_GT(texelAt(l, az, el + 2.0)[0], 30.0f);
  EXPECT_LT(texelAt(l, az, el + 3.5)[0], 2.0f);
}

TEST(EnvBuiltin, SkyIsBlueAtTheZenithAndPaleAtTheHorizon) {
  const EnvLevel& l = builtin().levels[0];
  double zen[3] = {0, 0, 0}, hor[3] = {0, 0, 0};
  for (int x = 0; x < l.width; ++x)
    for (int c = 0; c < 3; ++c) zen[c] += texel(l, x, 0)[c] / l.width;
  const float* h = texelAt(l, 100.0, 0.5);  // away from the panels and the sun
  for (int c = 0; c < 3; ++c) hor[c] = h[c];
  EXPECT_GT(zen[2], 1.5 * zen[0]);
  EXPECT_GT(zen[2], 1.5 * zen[1]);
  EXPECT_GT(zen[2], 0.3);
  EXPECT_LT(zen[2], 1.5);
  EXPECT_GT(hor[0], 0.5);
  EXPECT_LT(hor[2] / hor[0], 1.3);  // pale, not deep blue
  // Crisp horizon: the texel just below the horizon is much darker than the one just above.
  EXPECT_GT(luminance(texel(l, 800, l.height / 2 - 1)), 2.5 * luminance(texel(l, 800, l.height / 2)));
}

TEST(EnvBuiltin, FloorHasContrastAtTwoScales) {
  const EnvLevel& l = builtin().levels[0];
  double lo = 1e9, hi = 0;
  int bright = 0;
  for (int y = l.height * 3 / 4; y < l.height; ++y)
    for (int x = 0; x < l.width; ++x) {
      double v = luminance(texel(l, x, y));
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      bright += v > 1.0;  // grid lines
    }
  EXPECT_LT(lo, 0.3);
  EXPECT_GT(hi, 1.0);
  EXPECT_GT(bright, 100);
  EXPECT_LT(bright, l.width * l.height / 16);
}

TEST(EnvBuiltin, SoftboxPanels) {
  const EnvLevel& l = builtin().levels[0];
  const float* big = texelAt(l, -90.0, 25.0);
  EXPECT_NEAR(big[0], 9.0f, 1e-4);
  EXPECT_NEAR(big[2], 6.5f, 1e-4);
  const float* strip = texelAt(l, 150.0, 30.0);
  EXPECT_NEAR(strip[2], 12.0f, 1e-4);
  EXPECT_LT(texelAt(l, 155.0, 30.0)[2], 2.0f);  // narrow: 5 degrees away is sky
  const float* pink = texelAt(l, 15.0, 51.0);
  EXPECT_NEAR(pink[0], 13.0f, 1e-4);
  const float* green = texelAt(l, -157.0, 5.0);
  EXPECT_NEAR(green[1], 10.0f, 1e-4);
}

TEST(EnvBuiltin, MeanRadianceIsSensible) {
  const EnvLevel& top = builtin().levels.back();
  EXPECT_GT(top.rgba[1], 0.4f);
  EXPECT_LT(top.rgba[1], 3.0f);
  // Blur is visible: the coarse levels are far from the sun's peak.
  EXPECT_LT(top.rgba[0], 0.1f * builtin().report.maxValue);
}

TEST(EnvBuiltin, TexelsMatchTheShaderMapping) {
  // The sample grid's direction formula is kernel.glsl's latLongToDir: check a texel far inside a panel
  // by its direction rather than by index arithmetic.
  const EnvLevel& l = builtin().levels[0];
  const int x = 256, y = 184;  // u = 0.2505, v = 0.3604: azimuth -89.8, elevation 25.1
  shading::vec3 d = shading::latLongToDir(shading::vec2((x + 0.5) / l.width, (y + 0.5) / l.height));
  EXPECT_NEAR(std::atan2(d.x, -d.z) * 180.0 / M_PI, -89.8, 0.1);
  EXPECT_NEAR(std::asin(d.y) * 180.0 / M_PI, 25.1, 0.1);
  EXPECT_NEAR(texel(l, x, y)[0], 9.0f, 1e-4);
}

// ---- installed HDRIs ----------------------------------------------------------------------------------

TEST(EnvInstalled, FindsBlenderStudioLightsUnderTheEnvDir) {
  TempDir dir;
  for (const char* version : {"3.6", "4.0"}) {
    fs::path world = dir.path() / version / "datafiles/studiolights/world";
    fs::create_directories(world);
    writeBytes((world / "courtyard.exr").string(), "x");
    writeBytes((world / "forest.exr").string(), "x");
  }
  writeBytes((dir.path() / "4.0/datafiles/studiolights/world/readme.txt").string(), "x");
  ScopedEnv env("DIFFENV_HDRI_DIR", dir.path().string());
  EXPECT_EQ(findInstalledEnvironment("courtyard"),
            (dir.path() / "4.0/datafiles/studiolights/world/courtyard.exr").string());
  EXPECT_EQ(findInstalledEnvironment("forest.exr"),
            (dir.path() / "4.0/datafiles/studiolights/world/forest.exr").string());
  EXPECT_EQ(findInstalledEnvironment("nonexistent"), "");
  EXPECT_EQ(findInstalledEnvironment(""), "");
  std::vector<std::string> all = listInstalledEnvironments();
  int ours = 0;
  for (const std::string& p : all) ours += p.rfind(dir.path().string(), 0) == 0;
  EXPECT_EQ(ours, 4);
}

TEST(EnvInstalled, EnvDirMayHoldTheFilesDirectly) {
  TempDir dir;
  writeBytes(dir.file("night.hdr"), "x");
  ScopedEnv env("DIFFENV_HDRI_DIR", dir.path().string());
  EXPECT_EQ(findInstalledEnvironment("night"), dir.file("night.hdr"));
}

TEST(EnvInstalled, NothingFoundWithoutFiles) {
  TempDir dir;
  ScopedEnv env("DIFFENV_HDRI_DIR", dir.path().string());
  EXPECT_EQ(findInstalledEnvironment("definitely-not-an-hdri-name"), "");
}

}  // namespace
}  // namespace diffenv
