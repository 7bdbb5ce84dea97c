// settings.cpp — ViewerSettings <-> the settings file (its fields: the table, app/cli/settings_table.cpp), and
// the command line over it.
#include "app/cli/settings.h"

#include <cstdlib>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "app/cli/json_file.h"
#include "app/cli/scene_options.h"
#include "app/cli/settings_table.h"
#include "renderer/core/result.h"

namespace diffenv {

namespace fs = std::filesystem;
using nlohmann::json;

std::string defaultSettingsPath() {
  const char* xdg = std::getenv("XDG_CONFIG_HOME");
  if (xdg && *xdg) return (fs::path(xdg) / "diffenv" / "viewer.json").string();
  const char* home = std::getenv("HOME");
  if (home && *home) return (fs::path(home) / ".config" / "diffenv" / "viewer.json").string();
  return {};
}

json settingsToJson(const ViewerSettings& s) {
  json j = writeSettings(s);
  j["version"] = 1;
  return j;
}

ViewerSettings settingsFromJson(const json& j, const ViewerSettings& base, std::vector<SettingProblem>* problems) {
  ViewerSettings s = base;
  std::vector<SettingProblem> p = readSettings(j, s);
  if (problems) *problems = std::move(p);
  return s;
}

std::optional<ViewerSettings> loadSettingsFile(const std::string& path, std::string* warning) {
  std::error_code ec;
  if (path.empty() || !fs::exists(path, ec)) return std::nullopt;
  json j;
  try {
    j = readJsonFile(path, 1u << 20, "settings");
  } catch (const InputError& e) {
    if (warning) *warning = e.message + ", ignoring it";
    return std::nullopt;
  }
  if (!j.is_object()) {
    if (warning) *warning = path + ": not a JSON object, ignoring it";
    return std::nullopt;
  }
  std::vector<SettingProblem> problems;
  ViewerSettings s = settingsFromJson(j, ViewerSettings{}, &problems);
  if (!problems.empty() && warning) {  // one line: each bad field as every reader names it
    std::string line = path;
    for (size_t i = 0; i < problems.size(); ++i)
      line += (i ? "; " : ": ") + problems[i].field + ": " + problems[i].what;
    *warning = line + (problems.size() == 1 ? " (ignoring it)" : " (ignoring them)");
  }
  return s;
}

std::string saveSettingsFile(const std::string& path, const ViewerSettings& s) {
  if (path.empty()) return "no settings path";
  return writeFileAtomically(path, settingsToJson(s).dump(2) + "\n", "settings file");
}

ViewerSettings applyFlags(const ViewerSettings& saved, const SceneOptions& flags, const std::set<std::string>& given) {
  ViewerSettings s = saved;
  applyGivenFlags(flags.values, given, s);
  if (given.count("--method")) s.budget.pinEstimator = true;  // an estimator asked for by name is the one drawn
  return s;
}

}  // namespace diffenv
