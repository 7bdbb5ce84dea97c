// settings.h — the viewer's persistent panel state: JSON file, atomic save, flags override it.
#pragma once
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "app/cli/scene_options.h"
#include "app/viewer/budget.h"
#include "app/viewer/view_settings.h"
#include "renderer/core/settings.h"

namespace diffenv {

struct ViewerSettings {
  ShadingSettings shading;
  DisplaySettings display;
  bool accumulate = true;
  float previewScale = 0.5f;  // internal resolution while dragging with the frame budget off; 1 = off
  FrameBudget budget;         // the frame-budget controller (app/viewer/budget.h)
  bool showPanel = true;
  std::string model = "sphere";  // last model: path or "sphere"
  std::string env;               // last environment: path, installed name, or "" (built-in)
  int windowWidth = 1280, windowHeight = 720;
  ViewSettings views;  // split, cone and error views (app/viewer/view_settings.h)
};

// $XDG_CONFIG_HOME/diffenv/viewer.json, else ~/.config/diffenv/viewer.json ("" if neither is known).
std::string defaultSettingsPath();

nlohmann::json settingsToJson(const ViewerSettings& s);
// Starts from `base`; fields that are missing keep their value, fields with a bad type or value are
// skipped and named in `problems` (comma separated).
ViewerSettings settingsFromJson(const nlohmann::json& j, const ViewerSettings& base, std::string* problems);

// Reads the file. Missing: nullopt, silently. Corrupt (not JSON, not an object): nullopt and a
// one-line `warning`. Bad fields: the rest is used and `warning` names them.
std::optional<ViewerSettings> loadSettingsFile(const std::string& path, std::string* warning);

// Atomic write: a temporary file beside it, then rename; creates the folder. "" on success, else the error.
std::string saveSettingsFile(const std::string& path, const ViewerSettings& s);

// The flags on the command line override the saved settings: `given` holds the names of the flags the
// user gave ("scene", "--roughness", ...); --method also pins that estimator for the frame budget.
// Throws InputError for a bad flag value.
ViewerSettings applyFlags(const ViewerSettings& saved, const SceneOptions& flags, const std::set<std::string>& given);

}  // namespace diffenv
