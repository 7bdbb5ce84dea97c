// scene_options.h — the scene flags shared by render, reference, bench and the viewer, and what they load.
#pragma once
#include <optional>
#include <set>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
#include "renderer/cpu/pyramid.h"
#include "renderer/io/environment.h"

namespace diffenv {

struct SceneOptions {
  std::string scene = "sphere";  // .gltf/.glb path or "sphere"
  std::string env;               // file, installed name (e.g. courtyard), or empty = built-in
  std::string size = "800x600";
  std::optional<float> roughness;
  std::string checker;  // "A,B"
  float checkerScale = 8.0f;
  std::string camera;  // "YAW,PITCH,DIST"
  float exposure = 0.0f;
  std::string tonemap = "aces";
  std::string method = "paper";
  uint32_t samples = 16;
  uint32_t seed = 1;
  bool noBackground = false;
  float luminanceClamp = 0.0f;
  double envRotation = 0.0;  // --env-rotation: degrees about +Y
  std::string pyramid;       // "nodes=N,density=D,tolerance=E,build=..." for the prefiltered method
  std::string sceneFlag;     // --scene NAME|PATH: the same as SCENE; figure5, figure6: app/cli/figures.h

  bool noNormalMaps = false;  // --no-normal-maps: neither open the normal maps nor perturb with them
  std::string tint = "none";  // --tint none|basecolor

  // Set by a named scene (applyNamedSceneDefaults in app/cli/figures.h), never by a flag:
  std::set<std::string> implied;                 // flags whose values the named scene chose (the viewer takes them)
  std::optional<RoughnessMode> roughnessSource;  // the scene's roughness source when no --roughness/--checker
  double fovYDeg = 0.0;                          // vertical field of view in degrees; 0: the camera's default
  double targetOffsetY = 0.0;                    // the camera looks at the bounds centre raised by this (world units)
  glm::dvec2 fitExtent{0.0};                     // half width, half height about the target that "frame the model" fits
  // Set by a recipe (applyRecipe), never by a flag: a viewer screenshot's split view, the right side's method
  // and the divider as a fraction of the width; render draws it too.
  std::optional<std::pair<uint32_t, float>> split;
};

inline constexpr const char* kSceneFlagGroup = "Scene";

// Adds the flags to `app`, in the help group kSceneFlagGroup. `positionalScene`: SCENE is the first
// positional argument. --method, --tonemap and --samples are checked by CLI11 as they are parsed.
// Also installs `app`'s final callback, which resolves --scene against SCENE and applies a named
// scene's defaults (app/cli/figures.h) to the flags that were not given.
void addSceneOptions(CLI::App& app, SceneOptions& o, bool positionalScene = true);

// The scene flags given on `app`'s command line, by name ("scene" for SCENE, "--env", ...): the ones
// that override the viewer's settings file. Call after parsing.
std::set<std::string> givenSceneFlags(const CLI::App& app);

// The tone curves --tonemap (and compare's) accepts: the kTonemapNames and "none" (= clamp), any case.
CLI::IsMember tonemapNames();

// Each throws InputError with a one-line message on bad values or bad files.
struct Size {
  uint32_t width, height;
};
Size parseSize(const std::string& s);
Scene loadSceneOption(const std::string& scene);  // prints the loader's warnings to stderr
// The same, loading only what `content` uses (contentFrom: what shading with `s` needs).
Scene loadSceneOption(const std::string& scene, const SceneContent& content);
SceneContent contentFrom(const ShadingSettings& s);
Environment loadEnvironmentOption(const std::string& env);
ShadingSettings shadingFrom(const SceneOptions& o);
DisplaySettings displayFrom(const SceneOptions& o);
// `aspect`: width / height of the image the camera is for (a named scene that frames itself, figure6's
// row, fits its distance to it).
OrbitCamera cameraFrom(const SceneOptions& o, const Scene& scene, double aspect);
PyramidQuality pyramidFrom(const SceneOptions& o);

}  // namespace diffenv
