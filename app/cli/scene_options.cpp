// scene_options.cpp — parsing and validating the scene flags; loading the scene and environment they name.
#include "app/cli/scene_options.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

#include "app/cli/figures.h"
#include "app/cli/settings_table.h"
#include "renderer/core/result.h"
#include "renderer/core/strings.h"
#include "renderer/io/gltf_loader.h"
#include "shading_params.h"

namespace diffenv {

namespace {

std::vector<double> parseNumbers(const std::string& flag, const std::string& s, size_t count) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument("");
      out.push_back(v);
    } catch (const std::exception&) {
      throw InputError{flag + ": '" + s + "' is not " + std::to_string(count) + " comma-separated numbers"};
    }
  }
  if (out.size() != count)
    throw InputError{flag + ": '" + s + "' needs " + std::to_string(count) + " comma-separated numbers"};
  return out;
}

}  // namespace

void addSceneOptions(CLI::App& app, SceneOptions& o, unsigned command) {
  // Every scene flag is in the group "Scene": its own part of --help.
  if (command != kViewer) o.values.windowWidth = 800, o.values.windowHeight = 600;  // render's default size
  addSettingFlags(app, o.values, command, kSceneFlagGroup);
  auto scene = [](CLI::Option* opt) { return opt->group(kSceneFlagGroup); };
  CLI::Option* camera = scene(app.add_option(
      "--camera", o.camera, "YAW,PITCH,DIST: degrees, degrees, distance in bounding radii (0: frame the model)"));
  if (CLI::Option* index = app.get_option_no_throw("--camera-index")) index->excludes(camera);
  scene(app.add_option("--pyramid", o.pyramid,
                       "prefiltered method's pyramid: nodes=N,density=D,tolerance=E,build=auto|cpu|gpu "
                       "(grid nodes per cone half-angle, quadrature nodes per texel, level spacing error; default "
                       "nodes=12,density=1,tolerance=0.0025,build=auto)"));
  scene(app.add_option("--scene", o.sceneFlag,
                       "figure5 or figure6 (the paper's figures, with their own defaults that flags "
                       "override), or what SCENE takes"));
  // After parsing (the option values are stored by then): --scene vs SCENE, then a named scene's defaults.
  CLI::App* self = &app;
  app.final_callback([self, &o] {
    auto given = [self](const std::string& name) {
      const CLI::Option* opt = self->get_option_no_throw(name);
      return opt && opt->count() > 0;
    };
    if (given("--scene")) {
      if (given("scene") && o.values.model != o.sceneFlag)
        throw CLI::ValidationError("--scene",
                                   "the scene is given twice ('" + o.values.model + "' and '" + o.sceneFlag + "')");
      o.values.model = o.sceneFlag;
      o.implied.insert("scene");
    }
    applyNamedSceneDefaults(o, given);
  });
}

std::set<std::string> givenSceneFlags(const CLI::App& app) {
  std::set<std::string> given;
  for (const CLI::Option* opt : app.get_options())
    if ((opt->get_group() == kSceneFlagGroup || findSettingFlag(opt->get_name())) && opt->count() > 0)
      given.insert(opt->get_name());
  return given;
}

Size parseSize(const std::string& s) {
  unsigned w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%u%c%u%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
    throw InputError{"--size: '" + s + "' is not WxH (e.g. 1280x720)"};
  if (w < 1 || h < 1 || w > 16384 || h > 16384) throw InputError{"--size: " + s + " is outside 1x1 .. 16384x16384"};
  return {w, h};
}

Size sizeOf(const ViewerSettings& s) { return {uint32_t(s.windowWidth), uint32_t(s.windowHeight)}; }

Scene loadSceneOption(const std::string& scene) { return loadSceneOption(scene, SceneContent{}); }

Scene loadSceneOption(const std::string& scene, const SceneContent& content) {
  if (scene == "sphere") return makeSphereScene();
  if (isNamedScene(scene)) return makeNamedScene(scene);
  std::string ext = lowerExtension(scene);
  if (ext != ".gltf" && ext != ".glb")
    throw InputError{scene + ": not a scene (expected a .gltf or .glb file, 'sphere', 'figure5' or 'figure6')"};
  Result<Scene> r = loadGltf(scene, {}, nullptr, content);
  if (!r) throw InputError{r.error()};
  for (const std::string& w : r->warnings) std::fprintf(stderr, "diffenv: warning: %s\n", w.c_str());
  return r.take();
}

Environment loadEnvironmentOption(const std::string& env) {
  if (env.empty() || env == "builtin") return makeBuiltinEnvironment();
  std::string path = env;
  if (!std::filesystem::exists(path) && std::filesystem::path(env).extension().empty()) {
    path = findInstalledEnvironment(env);
    if (path.empty()) {
      std::string known;
      for (const std::string& n : listInstalledEnvironments()) known += (known.empty() ? "" : ", ") + n;
      throw InputError{
          env + ": no such file, and no installed environment of that name" +
          (known.empty() ? std::string(" (none installed; Debian: blender-data)") : " (installed: " + known + ")")};
    }
  }
  Result<Environment> r = loadEnvironment(path);
  if (!r) throw InputError{r.error()};
  const SanitizeReport& s = r->report;
  if (s.nanTexels || s.infTexels || s.negativeTexels || s.clampedTexels)
    std::fprintf(stderr, "diffenv: warning: %s: sanitised %ld NaN, %ld Inf, %ld negative, %ld over-range texels\n",
                 path.c_str(), s.nanTexels, s.infTexels, s.negativeTexels, s.clampedTexels);
  return r.take();
}

SceneContent contentFrom(const ShadingSettings& s) {
  SceneContent c;
  c.normalMaps = s.normalMaps;
  c.baseColor = s.tint == DE_TINT_BASECOLOR;
  return c;
}

PyramidQuality pyramidFrom(const SceneOptions& o) { return parsePyramidQuality(o.pyramid); }

OrbitCamera cameraFrom(const SceneOptions& o, const Scene& scene, double aspect) {
  OrbitCamera cam = defaultCamera(scene);
  if (o.fovYDeg > 0.0) cam.fovYDeg = o.fovYDeg;  // a named scene's lens and aim (app/cli/figures.h)
  cam.target.y += o.targetOffsetY;
  if (o.camera.empty() && o.values.cameraIndex) {  // the model's own camera (--camera-index N)
    const int i = *o.values.cameraIndex;
    const size_t n = scene.cameras.size();
    if (i < 0 || size_t(i) >= n)
      throw InputError{
          scene.name + ": camera index " + std::to_string(i) + ": the model has " +
          (n == 0 ? std::string("no cameras")
                  : std::to_string(n) + (n == 1 ? " camera (0)" : " cameras (0 .. " + std::to_string(n - 1) + ")"))};
    std::string note;
    cam = orbitFromSceneCamera(scene.cameras[size_t(i)], scene, &note);
    if (!note.empty())
      std::fprintf(stderr, "diffenv: warning: %s: camera %d (%s): %s\n", scene.name.c_str(), i,
                   scene.cameras[size_t(i)].name.c_str(), note.c_str());
    return cam;
  }
  if (!o.camera.empty()) {
    auto v = parseNumbers("--camera", o.camera, 3);
    if (v[1] < -90.0 || v[1] > 90.0) throw InputError{"--camera: pitch must be in -90 .. 90 degrees"};
    if (v[2] < 0.0 || v[2] > 1e6)
      throw InputError{"--camera: distance must be in 0 .. 1e6 bounding radii (0: frame the model)"};
    cam.yawDeg = v[0];
    cam.pitchDeg = v[1];
    cam.distance = v[2];
  }
  if (cam.distance <= 0.0 && (o.fitExtent.x > 0.0 || o.fitExtent.y > 0.0)) cam.distance = fitDistance(o, cam, aspect);
  return cam;
}

}  // namespace diffenv
