// settings.h — what the viewer remembers between runs and a screenshot recipe holds: the settings (one row
// each in app/cli/settings_table.cpp), the viewer's settings file (JSON, atomic save), the flags over it.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "renderer/core/camera.h"
#include "renderer/core/settings.h"

namespace diffenv {

struct SceneOptions;    // app/cli/scene_options.h
struct SettingProblem;  // app/cli/settings_table.h

// The frame budget's part of the panel and the settings file (the controller: app/viewer/budget.h).
struct FrameBudget {
  bool enabled = true;
  float targetMs = 33.0f;     // the interval to hold while moving
  bool pinEstimator = false;  // while moving, keep the user's estimator (the scale and samples still adapt)

  bool operator==(const FrameBudget&) const = default;
};

inline constexpr float kMinTargetMs = 5.0f, kMaxTargetMs = 1000.0f;

// The persistent controls of the kernel views (split, cone and error views: app/viewer/kernel_views.h).
struct ViewSettings {
  bool splitView = false;      // two estimators across a draggable divider: the panel's left, splitMethod right
  uint32_t splitMethod = 1;    // DE_METHOD_* (stratified)
  float splitPosition = 0.5f;  // the divider, as a fraction of the width, 0.05..0.95
  bool coneView = false;       // click a pixel: its r, b, cone and samples on an inset of the environment
  bool errorView = false;      // heat map of the error against the exact expectation, PSNR in the panel
  float errorOpacity = 0.85f;  // of the heat map over the image, 0..1
  float errorScale = 0.0f;     // display error at the top of the colour bar; 0: the largest in the map
  int errorReduction = 8;      // the reference is computed at 1/k of the window's size per side, 2..16

  bool operator==(const ViewSettings&) const = default;
};

struct ViewerSettings {
  ShadingSettings shading;
  DisplaySettings display;
  bool accumulate = true;
  float previewScale = 0.5f;  // internal resolution while dragging with the frame budget off; 1 = off
  FrameBudget budget;         // the frame-budget controller's settings (app/viewer/budget.h)
  bool showPanel = true;
  std::string model = "sphere";                // last model: path or "sphere"
  std::string env;                             // last environment: path, installed name, or "" (built-in)
  int windowWidth = 1280, windowHeight = 720;  // the window; render's image (--size)
  ViewSettings views;                          // split, cone and error views
  bool watchFiles = true;                      // reload the model and the environment when they change on disk
  std::optional<int> cameraIndex;              // the model's own camera N (glTF cameras) instead of the orbit's
  // Ctrl+1..9 in the viewer: views kept per model (its path as `model` holds it), slot 1..9 -> the exact camera.
  std::map<std::string, std::map<int, OrbitCamera>> bookmarks;
  int screenshotScale = 1;  // a screenshot is this many times the window's size per side (same framing)
};

// $XDG_CONFIG_HOME/diffenv/viewer.json, else ~/.config/diffenv/viewer.json ("" if neither is known).
std::string defaultSettingsPath();

// Every setting with a key in the table, and "version": 1.
nlohmann::json settingsToJson(const ViewerSettings& s);
// Starts from `base`; fields that are missing keep their value, fields with a bad type or value keep it too and
// are listed in `problems` (in the table's order); fields the table does not know are ignored.
ViewerSettings settingsFromJson(const nlohmann::json& j, const ViewerSettings& base,
                                std::vector<SettingProblem>* problems);

// Reads the file. Missing: nullopt, silently. Corrupt (not JSON, not an object): nullopt and a
// one-line `warning`. Bad fields: the rest is used and `warning` names them ("FILE: FIELD: what is wrong").
std::optional<ViewerSettings> loadSettingsFile(const std::string& path, std::string* warning);

// Atomic write: a temporary file beside it, then rename; creates the folder. "" on success, else the error.
std::string saveSettingsFile(const std::string& path, const ViewerSettings& s);

// The flags on the command line override the saved settings: `given` holds the names of the flags the
// user gave ("scene", "--roughness", ...); --method also pins that estimator for the frame budget.
ViewerSettings applyFlags(const ViewerSettings& saved, const SceneOptions& flags, const std::set<std::string>& given);

}  // namespace diffenv
