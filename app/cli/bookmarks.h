// bookmarks.h — the viewer's bookmarks (Ctrl+1..9 store the view, 1..9 return to it) as a setting: in the
// settings file, {"MODEL": {"1": CAMERA, ...}, ...}, CAMERA the exact camera as a recipe holds it.
#pragma once
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "app/cli/settings_table.h"
#include "renderer/core/camera.h"

namespace diffenv {

inline constexpr int kBookmarkSlots = 9;  // 1..9

// The `bookmarks` row's reader, writer and copy (app/cli/settings_table.cpp).
SettingCodec bookmarksCodec();

// A camera as the recipe writes it: yawDeg, pitchDeg, distance (radii), target [x, y, z], radius, fovYDeg.
nlohmann::json cameraToJson(const OrbitCamera& c);
// The same, read and checked (the recipe's ranges); "" or what is wrong ("pitchDeg: must be in -90 .. 90").
std::string cameraFromJson(const nlohmann::json& j, OrbitCamera* out);

}  // namespace diffenv
