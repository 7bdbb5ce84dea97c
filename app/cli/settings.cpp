// settings.cpp — ViewerSettings <-> JSON, the settings file, and command-line overrides.
#include "app/cli/settings.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/cli/scene_options.h"
#include "renderer/core/result.h"
#include "shading_params.h"

namespace diffenv {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Reads j[key] into `out` if present, of the right type and accepted by `ok`; else notes the problem.
template <class T, class Ok>
void field(const json& j, const char* key, T& out, std::string* problems, Ok ok) {
  auto it = j.find(key);
  if (it == j.end()) return;
  try {
    T v = it->get<T>();
    if (ok(v)) {
      out = v;
      return;
    }
  } catch (const json::exception&) {}
  if (problems) *problems += (problems->empty() ? "" : ", ") + std::string(key);
}

// The tone curve and roughness source as written by settingsToJson (lower case); the method in any case.
template <size_t N>
bool isName(const std::array<const char*, N>& names, const std::string& v) {
  for (const char* n : names)
    if (v == n) return true;
  return false;
}

bool unit(float v) { return std::isfinite(v) && v >= 0.0f && v <= 1.0f; }

// A float as the shortest decimal that reads back as the same float (0.6, not 0.6000000238418579).
double tidy(float v) {
  char buf[32];
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, double(v));
    if (std::strtof(buf, nullptr) == v) break;
  }
  return std::strtod(buf, nullptr);
}

}  // namespace

std::string defaultSettingsPath() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg && *xdg) return (fs::path(xdg) / "diffenv" / "viewer.json").string();
  const char* home = std::getenv("HOME");
  if (home && *home) return (fs::path(home) / ".config" / "diffenv" / "viewer.json").string();
  return {};
}

// Every field but the kernel views' (view_settings.cpp adds those).
static json baseSettingsJson(const ViewerSettings& s) {
  const ShadingSettings& sh = s.shading;
  return json{{"version", 1},
              {"model", s.model},
              {"environment", s.env},
              {"roughnessSource", roughnessSourceName(sh.roughnessMode)},
              {"roughness", tidy(sh.uniformRoughness)},
              {"checkerA", tidy(sh.checkerA)},
              {"checkerB", tidy(sh.checkerB)},
              {"checkerScale", tidy(sh.checkerScale)},
              {"method", methodName(sh.method)},
              {"samples", sh.samples},
              {"seed", sh.seed},
              {"background", sh.background},
              {"luminanceClamp", tidy(sh.luminanceClamp)},
              {"envRotation", tidy(float(wrapDegrees(sh.envRotationDeg)))},
              {"normalMaps", sh.normalMaps},
              {"tint", tintName(sh.tint)},
              {"accumulate", s.accumulate},
              {"previewScale", tidy(s.previewScale)},
              {"frameBudget", s.budget.enabled},
              {"frameTargetMs", tidy(s.budget.targetMs)},
              {"pinEstimator", s.budget.pinEstimator},
              {"exposure", tidy(s.display.exposureEv)},
              {"tonemap", tonemapName(s.display.tonemap)},
              {"showPanel", s.showPanel},
              {"windowWidth", s.windowWidth},
              {"windowHeight", s.windowHeight}};
}

json settingsToJson(const ViewerSettings& s) {
  json j = baseSettingsJson(s);
  viewSettingsToJson(s.views, j);
  return j;
}

ViewerSettings settingsFromJson(const json& j, const ViewerSettings& base, std::string* problems) {
  ViewerSettings s = base;
  ShadingSettings& sh = s.shading;
  auto any = [](const auto&) { return true; };
  field(j, "model", s.model, problems, [](const std::string& v) { return !v.empty(); });
  field(j, "environment", s.env, problems, any);
  std::string rough = roughnessSourceName(sh.roughnessMode);
  field(j, "roughnessSource", rough, problems, [](const std::string& v) { return isName(kRoughnessSourceNames, v); });
  sh.roughnessMode = *roughnessSourceFromName(rough);
  field(j, "roughness", sh.uniformRoughness, problems, unit);
  field(j, "checkerA", sh.checkerA, problems, unit);
  field(j, "checkerB", sh.checkerB, problems, unit);
  field(j, "checkerScale", sh.checkerScale, problems,
        [](float v) { return std::isfinite(v) && v > 0.0f && v <= 1e6f; });
  std::string method = methodName(sh.method);
  field(j, "method", method, problems, [](const std::string& v) { return methodFromName(v).has_value(); });
  sh.method = *methodFromName(method);
  field(j, "samples", sh.samples, problems, [](uint32_t v) { return v >= 1 && v <= 65536; });
  field(j, "seed", sh.seed, problems, any);
  field(j, "background", sh.background, problems, any);
  field(j, "luminanceClamp", sh.luminanceClamp, problems, [](float v) { return std::isfinite(v) && v >= 0.0f; });
  field(j, "envRotation", sh.envRotationDeg, problems,
        [](float v) { return std::isfinite(v) && std::fabs(v) <= 1e6f; });
  sh.envRotationDeg = float(wrapDegrees(sh.envRotationDeg));
  field(j, "normalMaps", sh.normalMaps, problems, any);
  std::string tint = tintName(sh.tint);
  field(j, "tint", tint, problems, [](const std::string& v) { return tintFromName(v).has_value(); });
  sh.tint = *tintFromName(tint);
  field(j, "accumulate", s.accumulate, problems, any);
  field(j, "previewScale", s.previewScale, problems,
        [](float v) { return std::isfinite(v) && v >= 0.1f && v <= 1.0f; });
  field(j, "frameBudget", s.budget.enabled, problems, any);
  field(j, "frameTargetMs", s.budget.targetMs, problems,
        [](float v) { return std::isfinite(v) && v >= kMinTargetMs && v <= kMaxTargetMs; });
  field(j, "pinEstimator", s.budget.pinEstimator, problems, any);
  field(j, "exposure", s.display.exposureEv, problems,
        [](float v) { return std::isfinite(v) && std::fabs(v) <= 40.0f; });
  std::string tonemap = tonemapName(s.display.tonemap);
  field(j, "tonemap", tonemap, problems, [](const std::string& v) { return isName(kTonemapNames, v); });
  s.display.tonemap = *tonemapFromName(tonemap);
  field(j, "showPanel", s.showPanel, problems, any);
  field(j, "windowWidth", s.windowWidth, problems, [](int v) { return v >= 64 && v <= 16384; });
  field(j, "windowHeight", s.windowHeight, problems, [](int v) { return v >= 64 && v <= 16384; });
  viewSettingsFromJson(j, s.views, problems);
  return s;
}

std::optional<ViewerSettings> loadSettingsFile(const std::string& path, std::string* warning) {
  std::error_code ec;
  if (path.empty() || !fs::exists(path, ec)) return std::nullopt;
  std::ifstream f(path, std::ios::binary);
  std::ostringstream text;
  text << f.rdbuf();
  if (!f && !f.eof()) {
    if (warning) *warning = path + ": cannot read the settings file, ignoring it";
    return std::nullopt;
  }
  json j = json::parse(text.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    if (warning)
      *warning = path +
                 (j.is_discarded() ? ": settings file is not valid JSON" : ": settings file is not a JSON object") +
                 ", ignoring it";
    return std::nullopt;
  }
  std::string problems;
  ViewerSettings s = settingsFromJson(j, ViewerSettings{}, &problems);
  if (!problems.empty() && warning) *warning = path + ": ignoring bad settings: " + problems;
  return s;
}

std::string saveSettingsFile(const std::string& path, const ViewerSettings& s) {
  if (path.empty()) return "no settings path";
  fs::path dest(path);
  std::error_code ec;
  if (!dest.parent_path().empty()) fs::create_directories(dest.parent_path(), ec);
  fs::path temp = dest.parent_path() / ("." + dest.filename().string() + ".tmp" + std::to_string(::getpid()));
  {
    std::ofstream f(temp, std::ios::binary | std::ios::trunc);
    f << settingsToJson(s).dump(2) << "\n";
    f.flush();
    if (!f) {
      fs::remove(temp, ec);
      return path + ": cannot write the settings file";
    }
  }
  fs::rename(temp, dest, ec);
  if (ec) {
    fs::remove(temp, ec);
    return path + ": cannot replace the settings file (" + ec.message() + ")";
  }
  return {};
}

ViewerSettings applyFlags(const ViewerSettings& saved, const SceneOptions& flags, const std::set<std::string>& given) {
  // Validate every flag (the defaults are valid) before taking the given ones.
  const ShadingSettings fs = shadingFrom(flags);
  const DisplaySettings fd = displayFrom(flags);
  auto has = [&](const char* name) { return given.count(name) > 0; };
  ViewerSettings s = saved;
  ShadingSettings& sh = s.shading;
  if (has("scene")) s.model = flags.scene;
  if (has("--env")) s.env = flags.env;
  if (has("--size")) {
    Size z = parseSize(flags.size);
    s.windowWidth = int(z.width);
    s.windowHeight = int(z.height);
  }
  if (has("--roughness")) {
    sh.roughnessMode = RoughnessMode::Uniform;
    sh.uniformRoughness = fs.uniformRoughness;
  }
  if (has("--checker")) {
    sh.roughnessMode = RoughnessMode::Checker;
    sh.checkerA = fs.checkerA;
    sh.checkerB = fs.checkerB;
  }
  if (has("--checker-scale")) sh.checkerScale = fs.checkerScale;
  if (has("--method")) {
    sh.method = fs.method;
    s.budget.pinEstimator = true;  // an estimator asked for by name is the one drawn, moving or still
  }
  if (has("--samples")) sh.samples = fs.samples;
  if (has("--seed")) sh.seed = fs.seed;
  if (has("--no-background")) sh.background = fs.background;
  if (has("--luminance-clamp")) sh.luminanceClamp = fs.luminanceClamp;
  if (has("--env-rotation")) sh.envRotationDeg = fs.envRotationDeg;
  if (has("--no-normal-maps")) sh.normalMaps = fs.normalMaps;
  if (has("--tint")) sh.tint = fs.tint;
  if (has("--exposure")) s.display.exposureEv = fd.exposureEv;
  if (has("--tonemap")) s.display.tonemap = fd.tonemap;
  return s;
}

}  // namespace diffenv
