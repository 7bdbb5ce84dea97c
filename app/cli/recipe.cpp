// recipe.cpp — the screenshot recipe's JSON: writing it, reading it strictly, and turning it into render flags.
#include "app/cli/recipe.h"

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/cli/json_file.h"
#include "app/cli/settings_table.h"
#include "renderer/core/result.h"

namespace diffenv {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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
  if (!std::isfinite(d) || d < lo || d > hi) bad(path, field, "must be in " + numberText(lo) + " .. " + numberText(hi));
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

// The settings, strictly: every key a setting of the table (or "version"), every value good.
ViewerSettings settingsOf(const json& j, const std::string& path, const std::string& where) {
  if (!j.is_object()) bad(path, where.empty() ? "settings" : where.substr(0, where.size() - 1), "must be an object");
  std::set<std::string> known{"version"};
  for (const Setting& row : settingTable())
    if (row.key) known.insert(row.key);
  onlyKnown(j, path, known, where);
  ViewerSettings s;
  const std::vector<SettingProblem> problems = readSettings(j, s);
  if (!problems.empty()) bad(path, where + problems.front().field, problems.front().what);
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
  j["settings"].erase("bookmarks");  // the viewer's, not what made the image
  if (r.camera) {
    const OrbitCamera& c = *r.camera;
    j["camera"] = json{{"yawDeg", c.yawDeg},     {"pitchDeg", c.pitchDeg},
                       {"distance", c.distance}, {"target", {c.target.x, c.target.y, c.target.z}},
                       {"radius", c.radius},     {"fovYDeg", c.fovYDeg}};
  }
  return j;
}

std::string saveRecipe(const std::string& path, const ShotRecipe& r) {
  return writeFileAtomically(path, recipeToJson(r).dump(2) + "\n", "recipe");
}

ShotRecipe loadRecipe(const std::string& path) {
  const json j = readJsonFile(path, 1u << 20, "settings");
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
  r.settings = settingsOf(j.at("settings"), path, "settings.");
  if (j.contains("width") || j.contains("height")) {
    r.width = count(member(j, path, "width", ""), path, "width", 1, 16384);
    r.height = count(member(j, path, "height", ""), path, "height", 1, 16384);
  }
  if (j.contains("accumulatedFrames"))
    r.frames = count(j.at("accumulatedFrames"), path, "accumulatedFrames", 1, 10000000);
  if (j.contains("camera")) r.camera = cameraOf(j.at("camera"), path);
  for (const char* text : {"diffenv", "image", "device"})
    if (j.contains(text) && !j.at(text).is_string()) bad(path, text, "must be a string");
  if (j.contains("image")) r.image = j.at("image").get<std::string>();
  if (j.contains("device")) r.device = j.at("device").get<std::string>();
  return r;
}

void applyRecipe(const ShotRecipe& r, const std::set<std::string>& given, SceneOptions& scene, uint32_t& frames,
                 std::optional<OrbitCamera>& camera) {
  auto has = [&](const char* name) { return given.count(name) > 0; };
  ViewerSettings s = applyFlags(r.settings, scene, given);  // the flags given win over the file
  if (!has("--size") && r.width) s.windowWidth = int(r.width), s.windowHeight = int(r.height);  // the image's size
  scene.values = s;
  if (!has("--frames") && r.frames) frames = r.frames;
  if (!has("--camera") && !has("--camera-index") && r.camera) camera = r.camera;  // the exact camera, else those
  // The split view, unless --method asks for one estimator.
  scene.split.reset();
  if (s.views.splitView && !has("--method")) scene.split = std::pair{s.views.splitMethod, s.views.splitPosition};
}

}  // namespace diffenv
