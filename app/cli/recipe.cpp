// recipe.cpp — the screenshot recipe's JSON: writing it, reading it strictly, and turning it into render flags.
#include "app/cli/recipe.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "renderer/core/result.h"

namespace diffenv {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Shortest decimal that reads back as the same float, for flag strings and JSON alike.
std::string exact(double v) {
  char buf[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}
std::string exactF(float v) {
  char buf[40];
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, double(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  return buf;
}

[[noreturn]] void bad(const std::string& path, const std::string& field, const std::string& what) {
  throw InputError{path + ": " + field + ": " + what};
}

const json& member(const json& j, const std::string& path, const char* key, const std::string& where) {
  auto it = j.find(key);
  if (it == j.end()) bad(path, where + key, "missing");
  return *it;
}

double number(const json& v, const std::string& path, const std::string& field, double lo, double hi) {
  if (!v.is_number()) bad(path, field, "must be a number");
  double d = v.get<double>();
  if (!std::isfinite(d) || d < lo || d > hi) bad(path, field, "must be in " + exact(lo) + " .. " + exact(hi));
  return d;
}

uint32_t count(const json& v, const std::string& path, const std::string& field, uint32_t lo, uint32_t hi) {
  if (!v.is_number_integer() && !v.is_number_unsigned()) bad(path, field, "must be a whole number");
  long long n = v.get<long long>();
  if (n < lo || n > hi) bad(path, field, "must be in " + std::to_string(lo) + " .. " + std::to_string(hi));
  return uint32_t(n);
}

// Every key of `j` must be one of `known`; the first that is not is the error.
void onlyKnown(const json& j, const std::string& path, const std::set<std::string>& known, const std::string& where) {
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key())) bad(path, where + it.key(), "unknown field");
}

ViewerSettings settingsOf(const json& j, const std::string& path, const std::string& where) {
  if (!j.is_object()) bad(path, where.empty() ? "settings" : where.substr(0, where.size() - 1), "must be an object");
  std::set<std::string> known;
  const json defaults = settingsToJson(ViewerSettings{});
  for (auto it = defaults.begin(); it != defaults.end(); ++it) known.insert(it.key());
  onlyKnown(j, path, known, where);
  std::string problems;
  ViewerSettings s = settingsFromJson(j, ViewerSettings{}, &problems);
  if (!problems.empty()) {
    const std::string first = problems.substr(0, problems.find(','));
    bad(path, where + first, "bad value " + j.at(first).dump());
  }
  return s;
}

OrbitCamera cameraOf(const json& j, const std::string& path) {
  const std::string w = "camera.";
  if (!j.is_object()) bad(path, "camera", "must be an object");
  onlyKnown(j, path, {"yawDeg", "pitchDeg", "distance", "target", "radius", "fovYDeg"}, w);
  OrbitCamera c;
  c.yawDeg = number(member(j, path, "yawDeg", w), path, w + "yawDeg", -1e6, 1e6);
  c.pitchDeg = number(member(j, path, "pitchDeg", w), path, w + "pitchDeg", -90.0, 90.0);
  c.distance = number(member(j, path, "distance", w), path, w + "distance", 1e-3, 1e6);
  c.radius = number(member(j, path, "radius", w), path, w + "radius", 1e-30, 1e30);
  c.fovYDeg = number(member(j, path, "fovYDeg", w), path, w + "fovYDeg", 1.0, 179.0);
  const json& t = member(j, path, "target", w);
  if (!t.is_array() || t.size() != 3) bad(path, w + "target", "must be [x, y, z]");
  for (int i = 0; i < 3; ++i) c.target[i] = number(t[i], path, w + "target", -1e30, 1e30);
  return c;
}

}  // namespace

const char* diffenvVersion() { return DIFFENV_VERSION; }

std::string recipePathFor(const std::string& imagePath) {
  return fs::path(imagePath).replace_extension(".json").string();
}

json recipeToJson(const ShotRecipe& r) {
  json j{{"diffenv", diffenvVersion()},
         {"image", r.image},
         {"device", r.device},
         {"width", r.width},
         {"height", r.height},
         {"accumulatedFrames", r.frames},
         {"samplesPerPixel", uint64_t(r.frames) * r.settings.shading.samples},
         {"settings", settingsToJson(r.settings)}};
  if (r.camera) {
    const OrbitCamera& c = *r.camera;
    j["camera"] = json{{"yawDeg", c.yawDeg},     {"pitchDeg", c.pitchDeg},
                       {"distance", c.distance}, {"target", {c.target.x, c.target.y, c.target.z}},
                       {"radius", c.radius},     {"fovYDeg", c.fovYDeg}};
  }
  return j;
}

std::string saveRecipe(const std::string& path, const ShotRecipe& r) {
  fs::path dest(path);
  fs::path temp = dest.parent_path() / ("." + dest.filename().string() + ".tmp" + std::to_string(::getpid()));
  std::error_code ec;
  {
    std::ofstream f(temp, std::ios::binary | std::ios::trunc);
    f << recipeToJson(r).dump(2) << "\n";
    f.flush();
    if (!f) {
      fs::remove(temp, ec);
      return path + ": cannot write the recipe";
    }
  }
  fs::rename(temp, dest, ec);
  if (ec) {
    fs::remove(temp, ec);
    return path + ": cannot write the recipe (" + ec.message() + ")";
  }
  return {};
}

ShotRecipe loadRecipe(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError{path + ": no such file"};
  if (fs::file_size(path, ec) > (1u << 20)) throw InputError{path + ": larger than 1 MiB, not a settings file"};
  std::ifstream f(path, std::ios::binary);
  std::ostringstream text;
  text << f.rdbuf();
  json j = json::parse(text.str(), nullptr, false);
  if (j.is_discarded()) throw InputError{path + ": not valid JSON"};
  if (!j.is_object()) throw InputError{path + ": not a JSON object"};
  ShotRecipe r;
  if (!j.contains("settings")) {  // a viewer settings file
    r.settings = settingsOf(j, path, "");
    return r;
  }
  onlyKnown(
      j, path,
      {"diffenv", "image", "device", "width", "height", "accumulatedFrames", "samplesPerPixel", "settings", "camera"},
      "");
  r.settings = settingsOf(j["settings"], path, "settings.");
  if (j.contains("width") || j.contains("height")) {
    r.width = count(member(j, path, "width", ""), path, "width", 1, 16384);
    r.height = count(member(j, path, "height", ""), path, "height", 1, 16384);
  }
  if (j.contains("accumulatedFrames")) r.frames = count(j["accumulatedFrames"], path, "accumulatedFrames", 1, 10000000);
  if (j.contains("camera")) r.camera = cameraOf(j["camera"], path);
  for (const char* text : {"diffenv", "image", "device"})
    if (j.contains(text) && !j[text].is_string()) bad(path, text, "must be a string");
  if (j.contains("image")) r.image = j["image"].get<std::string>();
  if (j.contains("device")) r.device = j["device"].get<std::string>();
  return r;
}

void applyRecipe(const ShotRecipe& r, const std::set<std::string>& given, SceneOptions& scene, uint32_t& frames,
                 std::optional<OrbitCamera>& camera) {
  auto has = [&](const char* name) { return given.count(name) > 0; };
  const ViewerSettings& s = r.settings;
  const ShadingSettings& sh = s.shading;
  if (!has("scene")) scene.scene = s.model;
  if (!has("--env")) scene.env = s.env;
  if (!has("--size"))
    scene.size = r.width ? std::to_string(r.width) + "x" + std::to_string(r.height)
                         : std::to_string(s.windowWidth) + "x" + std::to_string(s.windowHeight);
  if (!has("--roughness") && !has("--checker")) {
    scene.roughness.reset();
    scene.checker.clear();
    if (sh.roughnessMode == RoughnessMode::Uniform) scene.roughness = sh.uniformRoughness;
    if (sh.roughnessMode == RoughnessMode::Checker) scene.checker = exactF(sh.checkerA) + "," + exactF(sh.checkerB);
  }
  if (!has("--checker-scale")) scene.checkerScale = sh.checkerScale;
  if (!has("--method")) scene.method = methodName(sh.method);
  if (!has("--samples")) scene.samples = sh.samples;
  if (!has("--seed")) scene.seed = sh.seed;
  if (!has("--no-background")) scene.noBackground = !sh.background;
  if (!has("--luminance-clamp")) scene.luminanceClamp = sh.luminanceClamp;
  if (!has("--env-rotation")) scene.envRotation = sh.envRotationDeg;
  if (!has("--no-normal-maps")) scene.noNormalMaps = !sh.normalMaps;
  if (!has("--tint")) scene.tint = tintName(sh.tint);
  if (!has("--exposure")) scene.exposure = s.display.exposureEv;
  if (!has("--tonemap")) scene.tonemap = tonemapName(s.display.tonemap);
  if (!has("--frames") && r.frames) frames = r.frames;
  if (!has("--camera") && r.camera) camera = r.camera;
}

}  // namespace diffenv
