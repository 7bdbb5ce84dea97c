// environment.cpp — loading and sanitising lat-long HDR environments, the built-in studio sky, installed HDRIs.
#include "renderer/io/environment.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <new>
#include <system_error>

#include <OpenImageIO/imageio.h>

#include "renderer/core/parallel.h"
#include "renderer/core/strings.h"
#include "renderer/io/data_dirs.h"
#include "renderer/io/hdr_header.h"
#include "renderer/io/oiio_input.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;

// ---- loading --------------------------------------------------------------------------------------------

std::string oneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.empty() ? std::string("unknown error") : s;
}

Result<Environment> failFor(const std::string& path, const std::string& cause) {
  return Result<Environment>::fail(path + ": " + oneLine(cause));
}

// Refuses what is not a regular, non-empty file within the size limit (a FIFO would block open()).
std::string checkFile(const std::string& path, const EnvLimits& limits) {
  std::error_code ec;
  fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) return "no such file";
  if (!fs::is_regular_file(st)) return "not a regular file";
  const auto size = fs::file_size(path, ec);
  if (ec) return "cannot read the file size: " + ec.message();
  if (size == 0) return "empty file";
  if (size > static_cast<std::uintmax_t>(std::max(0ll, limits.maxFileBytes)))
    return "file is " + std::to_string(size) + " bytes, more than the " + std::to_string(limits.maxFileBytes) +
           "-byte limit";
  return {};
}

constexpr int kMaxChannels = 1024;

// OIIO allocates whole tiles: a corrupt EXR claiming 16M-pixel-wide tiles on a tiny image costs gigabytes.
std::string checkTiles(const OIIO::ImageSpec& s, const EnvLimits& limits) {
  if (s.tile_width <= 0 && s.tile_height <= 0) return {};
  const long long tw = s.tile_width, th = s.tile_height, td = std::max(s.tile_depth, 1);
  const bool plausible = tw > 0 && th > 0 && td == 1 && (tw <= s.width || tw <= 4096) &&
                         (th <= s.height || th <= 4096) && tw * th <= limits.maxPixels;
  if (plausible) return {};
  return "tiles of " + std::to_string(tw) + "x" + std::to_string(th) + " pixels are implausible for a " +
         std::to_string(s.width) + "x" + std::to_string(s.height) + " image";
}

std::string checkSpec(const OIIO::ImageSpec& s, const EnvLimits& limits) {
  const std::string claim = "header claims " + std::to_string(s.width) + "x" + std::to_string(s.height) + " pixels";
  if (s.width <= 0 || s.height <= 0) return claim + ", an empty image";
  if (s.width > limits.maxDimension || s.height > limits.maxDimension)
    return claim + ", more than the " + std::to_string(limits.maxDimension) + "-pixel limit per side";
  if (static_cast<long long>(s.width) * s.height > limits.maxPixels)  // both <= INT_MAX: no overflow
    return claim + ", more than the " + std::to_string(limits.maxPixels) + "-pixel limit";
  if (s.depth != 1) return "volume images (depth " + std::to_string(s.depth) + ") are not environments";
  if (s.deep) return "deep images are not environments";
  if (s.nchannels < 1) return "no channels";
  if (s.nchannels > kMaxChannels)
    return std::to_string(s.nchannels) + " channels, more than " + std::to_string(kMaxChannels);
  return checkTiles(s, limits);
}

// Reads the pixels of an opened, checked file into RGBA (grey copied to G and B); "" on success. The
// buffer grows band by band, so a corrupt file that claims a big image fails before its memory is touched.
std::string readPixels(OIIO::ImageInput& in, EnvLevel& level) {
  const OIIO::ImageSpec& spec = in.spec();
  const int channels = spec.nchannels >= 3 ? 3 : 1;  // grey (+ alpha, ignored) or RGB
  level.width = spec.width;
  level.height = spec.height;
  std::string error = readImageBands(in, channels, level.rgba);
  if (!error.empty()) return error;
  if (channels == 1)
    for (size_t i = 0; i < level.rgba.size(); i += 4) level.rgba[i + 1] = level.rgba[i + 2] = level.rgba[i];
  return {};
}

// ---- the built-in environment -----------------------------------------------------------------------------

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr int kSuper = 4;  // kSuper x kSuper samples per texel

struct Rgb {
  double r, g, b;
};

Rgb mix(Rgb a, Rgb b, double t) { return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t}; }

// A bright rectangle in (azimuth, elevation), degrees; azimuth 0 looks down -Z (u = 0.5), +90 is +X.
struct Panel {
  double az0, az1, el0, el1;
  Rgb radiance;
};

constexpr Panel kPanels[] = {
    {-110.0, -70.0, 12.0, 38.0, {9.0, 8.0, 6.5}},  // big warm softbox, left (u = 0.25)
    {148.0, 152.0, 3.0, 55.0, {5.0, 8.0, 12.0}},   // narrow cool strip light, behind
    {5.0, 25.0, 45.0, 57.0, {13.0, 8.0, 11.0}},    // medium pink panel, high and in front
    {-165.0, -150.0, 2.0, 9.0, {4.0, 10.0, 5.0}},  // small green box low on the horizon
};

constexpr double kSunElevation = 35.0, kSunAzimuth = 60.0, kSunRadius = 2.5;  // degrees
constexpr Rgb kSunRadiance = {60.0, 56.4, 50.4};
constexpr Rgb kZenith = {0.1, 0.22, 0.65};
constexpr Rgb kSkyHorizon = {0.75, 0.8, 0.92};
constexpr Rgb kFloorHaze = {0.22, 0.22, 0.23};  // the floor pattern's mean, which it fades to far away

struct Sample {
  double x, y, z;    // unit direction, as kernel.glsl's latLongToDir
  double azimuth;    // degrees
  double elevation;  // degrees
  const Rgb* sky;    // sky colour of this sample's row
};

// Checker of 1-unit tiles (0.08 / 0.36) with bright grid lines every half unit, on the plane y = -1.
Rgb floorColor(const Sample& s) {
  const double depth = -s.y;
  const double px = s.x / depth, pz = s.z / depth;
  const bool odd = (long(std::floor(px)) + long(std::floor(pz))) & 1;
  double v = odd ? 0.36 : 0.08;
  auto nearLine = [](double p) {
    double f = p * 2.0 - std::floor(p * 2.0);
    return f < 0.02 || f > 0.98;
  };
  if (nearLine(px) || nearLine(pz)) v = 1.0;
  const double fade = std::exp(-std::sqrt(px * px + pz * pz) / 8.0);
  return mix(kFloorHaze, Rgb{v, v, v * 1.02}, fade);
}

struct SunModel {
  double dx, dy, dz;  // direction
  double cosOuter;    // no sun beyond this
  double edge;        // soft edge width, radians (one texel)
};

// The sun over the sky: a disc with a one-texel soft edge and mild limb darkening (brightest at the centre).
Rgb withSun(const SunModel& sun, const Sample& s) {
  double c = s.x * sun.dx + s.y * sun.dy + s.z * sun.dz;
  if (c < sun.cosOuter) return *s.sky;
  const double angle = std::acos(std::min(c, 1.0)), radius = kSunRadius * kDeg;
  const double coverage = std::clamp((radius - angle) / sun.edge + 0.5, 0.0, 1.0);
  const double r = std::min(angle / radius, 1.0);
  const double limb = 0.75 + 0.25 * std::sqrt(1.0 - r * r);
  const Rgb disc{kSunRadiance.r * limb, kSunRadiance.g * limb, kSunRadiance.b * limb};
  return mix(*s.sky, disc, coverage);
}

Rgb radiance(const Sample& s, const SunModel& sun) {
  if (s.y < 0.0) return floorColor(s);
  for (const Panel& p : kPanels)
    if (s.azimuth >= p.az0 && s.azimuth <= p.az1 && s.elevation >= p.el0 && s.elevation <= p.el1) return p.radiance;
  return withSun(sun, s);
}

// Per-sub-row and per-sub-column values of the supersampling grid (the direction is separable).
struct Grid {
  std::vector<double> sinPhi, cosPhi, azimuth;        // kSuper * width
  std::vector<double> sinPolar, cosPolar, elevation;  // kSuper * height
  std::vector<Rgb> sky;
};

Grid makeGrid(int w, int h) {
  Grid g;
  const int sw = w * kSuper, sh = h * kSuper;
  for (int i = 0; i < sw; ++i) {
    double phi = ((i + 0.5) / sw - 0.5) * 2.0 * kPi;
    g.sinPhi.push_back(std::sin(phi));
    g.cosPhi.push_back(std::cos(phi));
    g.azimuth.push_back(phi / kDeg);
  }
  for (int j = 0; j < sh; ++j) {
    double polar = (j + 0.5) / sh * kPi;
    g.sinPolar.push_back(std::sin(polar));
    g.cosPolar.push_back(std::cos(polar));
    g.elevation.push_back(90.0 - polar / kDeg);
    g.sky.push_back(mix(kZenith, kSkyHorizon, std::pow(1.0 - std::max(g.cosPolar.back(), 0.0), 2.5)));
  }
  return g;
}

void renderRows(EnvLevel& level, const Grid& g, const SunModel& sun, int y0, int y1) {
  const int w = level.width;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < w; ++x) {
      Rgb sum{0, 0, 0};
      for (int j = y * kSuper; j < (y + 1) * kSuper; ++j)
        for (int i = x * kSuper; i < (x + 1) * kSuper; ++i) {
          Sample s{g.sinPolar[j] * g.sinPhi[i],
                   g.cosPolar[j],
                   -g.sinPolar[j] * g.cosPhi[i],
                   g.azimuth[i],
                   g.elevation[j],
                   &g.sky[j]};
          Rgb c = radiance(s, sun);
          sum = {sum.r + c.r, sum.g + c.g, sum.b + c.b};
        }
      float* p = &level.rgba[(size_t(y) * w + x) * 4];
      constexpr double inv = 1.0 / (kSuper * kSuper);
      p[0] = float(sum.r * inv);
      p[1] = float(sum.g * inv);
      p[2] = float(sum.b * inv);
      p[3] = 1.0f;
    }
}

SunModel makeSun(int width) {
  const double el = kSunElevation * kDeg, az = kSunAzimuth * kDeg;
  SunModel sun{std::cos(el) * std::sin(az), std::sin(el), -std::cos(el) * std::cos(az), 0.0, 2.0 * kPi / width};
  sun.cosOuter = std::cos(kSunRadius * kDeg + sun.edge);
  return sun;
}

// ---- installed HDRIs ------------------------------------------------------------------------------------

bool isEnvFile(const fs::path& p) {
  std::string ext = lowerExtension(p.string());
  std::error_code ec;
  return (ext == ".exr" || ext == ".hdr") && fs::is_regular_file(p, ec);
}

// The .exr/.hdr files directly in `dir`, sorted.
std::vector<std::string> envFilesIn(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (isEnvFile(it->path())) out.push_back(it->path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// Sub-directories of `dir`, newest-looking (largest name, e.g. Blender's version) first.
std::vector<fs::path> subdirsOf(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_directory(ec)) out.push_back(it->path());
  std::sort(out.begin(), out.end(), [](const fs::path& a, const fs::path& b) { return a > b; });
  return out;
}

// Folders that may hold HDRIs below one root: the root itself, Blender's studiolights/world, and the
// same under each version folder (<root>/<version>/datafiles/studiolights/world).
std::vector<fs::path> candidateDirs(const fs::path& root) {
  const fs::path world = fs::path("datafiles") / "studiolights" / "world";
  std::vector<fs::path> dirs{root, root / "studiolights" / "world", root / world};
  for (const fs::path& sub : subdirsOf(root)) dirs.push_back(sub / world);
  return dirs;
}

std::vector<fs::path> searchRoots() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("DIFFENV_HDRI_DIR"); env && *env) {
    std::string list(env);
    for (size_t start = 0; start <= list.size();) {
      size_t end = std::min(list.find(':', start), list.size());
      if (end > start) roots.emplace_back(list.substr(start, end - start));
      start = end + 1;
    }
  }
  for (const std::string& root : dataRoots()) roots.emplace_back(fs::path(root) / "hdri");  // what ships
  for (const char* dir : {"/usr/share/blender", "/usr/local/share/blender", "/usr/lib/blender", "/opt/blender"})
    roots.emplace_back(dir);
  return roots;
}

}  // namespace

void sanitizeLevel(EnvLevel& level, SanitizeReport& report) {
  report = SanitizeReport{};
  for (size_t i = 0; i + 3 < level.rgba.size(); i += 4) {
    float* p = &level.rgba[i];
    bool nan = false, inf = false, negative = false, clamped = false;
    for (int c = 0; c < 3; ++c) {
      float v = p[c];
      if (std::isnan(v)) {
        nan = true, v = 0.0f;
      } else if (std::isinf(v)) {
        inf = true, v = v > 0.0f ? kMaxRadiance : 0.0f;
      } else if (v < 0.0f) {
        negative = true, v = 0.0f;
      } else if (v > kMaxRadiance) {
        clamped = true, v = kMaxRadiance;
      }
      p[c] = v + 0.0f;  // -0 becomes +0
      report.maxValue = std::max(report.maxValue, p[c]);
    }
    p[3] = 1.0f;
    report.nanTexels += nan;
    report.infTexels += inf;
    report.negativeTexels += negative;
    report.clampedTexels += clamped;
  }
}

Result<Environment> loadEnvironment(const std::string& path, const EnvLimits& limits) {
  try {
    if (std::string bad = checkFile(path, limits); !bad.empty()) return failFor(path, bad);
    // Our own look at Radiance/OpenEXR headers first: OIIO allocates whatever they claim.
    const HeaderLimits headerLimits{limits.maxDimension, limits.maxPixels};
    if (std::string bad = precheckHeader(path, headerLimits); !bad.empty()) return failFor(path, bad);
    std::string error;
    auto in = openImageInput(path, error);
    if (!in) return failFor(path, "not a readable image: " + error);
    if (std::string bad = checkSpec(in->spec(), limits); !bad.empty()) return failFor(path, bad);
    Environment env;
    env.levels.resize(1);
    if (std::string bad = readPixels(*in, env.levels[0]); !bad.empty()) return failFor(path, bad);
    in.reset();
    sanitizeLevel(env.levels[0], env.report);
    buildMips(env);
    env.name = fs::path(path).filename().string();
    return Result<Environment>::ok(std::move(env));
  } catch (const std::bad_alloc&) { return failFor(path, "out of memory"); } catch (const std::exception& e) {
    return failFor(path, e.what());
  } catch (...) { return failFor(path, "unknown error while reading"); }
}

Environment makeBuiltinEnvironment(int width) {
  width = std::clamp(width, 2, 16384);
  Environment env;
  env.name = "builtin";
  env.levels.resize(1);
  EnvLevel& level = env.levels[0];
  level.width = width;
  level.height = width / 2;
  level.rgba.assign(size_t(level.width) * level.height * 4, 0.0f);
  const Grid grid = makeGrid(level.width, level.height);
  const SunModel sun = makeSun(width);
  // Rows are independent: blocks of them over a few threads; the result does not depend on the split.
  ParallelOptions po;
  po.threads = std::min(8, hardwareThreads());
  po.chunk = 16;
  parallelForChunks(0, level.height, po,
                    [&](int64_t y0, int64_t y1, int) { renderRows(level, grid, sun, int(y0), int(y1)); });
  sanitizeLevel(level, env.report);
  buildMips(env);
  return env;
}

std::vector<std::string> listInstalledEnvironments() {
  std::vector<std::string> out;
  for (const fs::path& root : searchRoots()) {
    std::error_code ec;
    if (!fs::is_directory(root, ec)) continue;
    for (const fs::path& dir : candidateDirs(root))
      for (std::string& file : envFilesIn(dir))
        if (std::find(out.begin(), out.end(), file) == out.end()) out.push_back(std::move(file));
  }
  return out;
}

std::string findInstalledEnvironment(const std::string& shortName) {
  if (shortName.empty()) return {};
  for (const std::string& file : listInstalledEnvironments()) {
    fs::path p(file);
    if (p.stem() == shortName || p.filename() == shortName) return file;
  }
  return {};
}

}  // namespace diffenv
