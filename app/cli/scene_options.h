// scene_options.h — the scene flags shared by render, reference, bench and the viewer, and what they load.
#pragma once
#include <optional>
#include <set>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "app/cli/settings.h"
#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
#include "renderer/cpu/pyramid.h"
#include "renderer/io/environment.h"

namespace diffenv {

struct SceneOptions {
  // What the setting flags set (app/cli/settings_table.h): the model (SCENE, --scene), the environment (--env),
  // the size (--size: windowWidth x windowHeight), the shading and display; where a flag is not given, the
  // command's default (render's size 800x600) or a named scene's.
  ViewerSettings values = ViewerSettings{};
  std::string camera;     // "YAW,PITCH,DIST"
  std::string pyramid;    // "nodes=N,density=D,tolerance=E,build=..." for the prefiltered method
  std::string sceneFlag;  // --scene NAME|PATH: the same as SCENE; figure5, figure6: app/cli/figures.h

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

// Adds the scene flags of `command` (kRender, kReference or kViewer: app/cli/settings_table.h) to `app`, in
// the help group kSceneFlagGroup: the table's flags for the command (each checked as it is parsed, into
// o.values), SCENE as the first positional argument, --scene, --camera and --pyramid. Also installs `app`'s
// final callback, which resolves --scene against SCENE and applies a named scene's defaults
// (app/cli/figures.h) to the flags that were not given.
void addSceneOptions(CLI::App& app, SceneOptions& o, unsigned command);

// The scene and setting flags given on `app`'s command line, by name ("scene" for SCENE, "--env", ...): the
// ones that override the viewer's settings file or a recipe. Call after parsing.
std::set<std::string> givenSceneFlags(const CLI::App& app);

// Each throws InputError with a one-line message on bad values or bad files.
struct Size {
  uint32_t width, height;
};
Size parseSize(const std::string& s);
// The image size the settings say (--size: windowWidth x windowHeight).
Size sizeOf(const ViewerSettings& s);
Scene loadSceneOption(const std::string& scene);  // prints the loader's warnings to stderr
// The same, loading only what `content` uses (contentFrom: what shading with `s` needs).
Scene loadSceneOption(const std::string& scene, const SceneContent& content);
SceneContent contentFrom(const ShadingSettings& s);
Environment loadEnvironmentOption(const std::string& env);
// `aspect`: width / height of the image the camera is for (a named scene that frames itself, figure6's
// row, fits its distance to it).
OrbitCamera cameraFrom(const SceneOptions& o, const Scene& scene, double aspect);
PyramidQuality pyramidFrom(const SceneOptions& o);

}  // namespace diffenv
