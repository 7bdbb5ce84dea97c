// settings.h — the viewer's persistent panel state (also what a screenshot recipe holds): JSON file, atomic
// save, flags override it.
#pragma once
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "app/cli/view_settings.h"
#include "renderer/core/settings.h"

namespace diffenv {

struct SceneOptions;  // app/cli/scene_options.h

// The frame budget's part of the panel and the settings file (the controller: app/viewer/budget.h).
struct FrameBudget {
  bool enabled = true;
  float targetMs = 33.0f;     // the interval to hold while moving
  bool pinEstimator = false;  // while moving, keep the user's estimator (the scale and samples still adapt)

  bool operator==(const FrameBudget&) const = default;
};

inline constexpr float kMinTargetMs = 5.0f, kMaxTargetMs = 1000.0f;

struct ViewerSettings {
  ShadingSettings shading;
  DisplaySettings display;
  bool accumulate = true;
  float previewScale = 0.5f;  // internal resolution while dragging with the frame budget off; 1 = off
  FrameBudget budget;         // the frame-budget controller's settings (app/viewer/budget.h)
  bool showPanel = true;
  std::string model = "sphere";  // last model: path or "sphere"
  std::string env;               // last environment: path, installed name, or "" (built-in)
  int windowWidth = 1280, windowHeight = 720;
  ViewSettings views;  // split, cone and error views (app/cli/view_settings.h)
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
