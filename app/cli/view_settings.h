// view_settings.h — the persistent controls of the kernel views (split, cone and error views) in viewer.json.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

namespace diffenv {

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

// Adds the fields to the settings object (flat keys, as the rest of viewer.json).
void viewSettingsToJson(const ViewSettings& v, nlohmann::json& j);
// Reads the fields present in `j`; a field of the wrong type or out of range keeps its value and its key
// is appended to `problems` (comma separated), as settingsFromJson does.
void viewSettingsFromJson(const nlohmann::json& j, ViewSettings& v, std::string* problems);

}  // namespace diffenv
