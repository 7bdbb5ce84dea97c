// recipe.h — everything that made an image, as JSON beside a viewer screenshot, and `render --settings FILE`.
//
// A recipe is the viewer's settings (model, environment, every shading and display parameter: the same
// fields as its settings file) plus what the settings file does not hold: the exact camera, the image size,
// the frames accumulated and the diffenv version. `render --settings` reads a recipe or a viewer settings
// file; the flags given on the command line override what it says.
#pragma once
#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "app/cli/scene_options.h"
#include "app/cli/settings.h"
#include "renderer/core/camera.h"

namespace diffenv {

// The version written into recipes and printed by --version (CMake's project version).
const char* diffenvVersion();

struct ShotRecipe {
  ViewerSettings settings;
  std::optional<OrbitCamera> camera;  // exact: yaw, pitch, distance in radii, target, radius, field of view
  uint32_t width = 0, height = 0;     // the image's size; 0: not in the file (a settings file: its window size)
  uint32_t frames = 0;                // frames in the running mean; 0: not in the file
  std::string image;                  // the image file the recipe describes (informational)
  std::string device;                 // the Vulkan device that rendered it (informational)
};

// x.png -> x.json (the recipe beside an image).
std::string recipePathFor(const std::string& imagePath);

nlohmann::json recipeToJson(const ShotRecipe& r);

// Writes the recipe atomically (a temporary file, then rename). "" on success, else a one-line error.
std::string saveRecipe(const std::string& path, const ShotRecipe& r);

// Reads a recipe, or a viewer settings file (the recipe's "settings" object on its own). Strict: an
// unknown field or a bad value throws InputError "FILE: FIELD: what is wrong" (one line; a setting's value
// is checked as its row in app/cli/settings_table.cpp says, the same as everywhere else).
ShotRecipe loadRecipe(const std::string& path);

// The render command's settings and frames from a recipe: every value the recipe holds, except where the
// user gave the flag (`given`, names as givenSceneFlags reports them; "--frames" for the frames); the image
// size is the recipe's (a settings file: its window size). Also sets `camera` to the recipe's exact camera
// unless --camera was given, and the split view unless --method was.
void applyRecipe(const ShotRecipe& r, const std::set<std::string>& given, SceneOptions& scene, uint32_t& frames,
                 std::optional<OrbitCamera>& camera);

}  // namespace diffenv
