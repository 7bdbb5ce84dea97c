// scene_options.cpp — parsing and validating the scene flags; loading the scene and environment they name.
#include "app/cli/scene_options.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <vector>

#include "app/cli/figures.h"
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

void checkUnit(const std::string& flag, double v) {
  if (!(v >= 0.0 && v <= 1.0)) throw InputError{flag + ": roughness " + std::to_string(v) + " is outside [0, 1]"};
}

}  // namespace

void addSceneOptions(CLI::App& app, SceneOptions& o, bool positionalScene) {
  // Every scene flag is in the group "Scene": its own part of --help, and how givenSceneFlags finds them.
  auto scene = [](CLI::Option* opt) { return opt->group(kSceneFlagGroup); };
  if (positionalScene) scene(app.add_option("scene", o.scene, "a .gltf/.glb model, or 'sphere' (default)"));
  scene(app.add_option("--env", o.env,
                       "environment: Radiance .hdr or OpenEXR lat-long file, or an installed name "
                       "(e.g. courtyard); default: the built-in one"));
  scene(app.add_option("--size", o.size, "image size WxH (default 800x600)"));
  scene(app.add_option("--roughness", o.roughness, "uniform roughness t in [0, 1] everywhere"));
  scene(app.add_option("--checker", o.checker, "checker of two roughness values A,B over the UVs (the paper's fig 5)"));
  scene(app.add_option("--checker-scale", o.checkerScale, "checker squares per UV unit (default 8)"));
  scene(app.add_option("--camera", o.camera,
                       "YAW,PITCH,DIST: degrees, degrees, distance in bounding radii (0: frame the model)"));
  scene(app.add_option("--exposure", o.exposure, "exposure in EV for tone-mapped output (default 0)"));
  scene(app.add_option("--tonemap", o.tonemap, "tone curve: " + joinNames(kTonemapNames) + " (default aces)"))
      ->transform(tonemapNames());
  scene(app.add_option("--method", o.method, "estimator: paper (default), stratified, filtered, prefiltered"))
      ->transform(CLI::IsMember(kMethodNames, CLI::ignore_case));
  scene(app.add_option("--samples", o.samples, "cone samples per pixel per frame (default 16)"))
      ->check(CLI::Range(1u, 65536u));
  scene(app.add_option("--seed", o.seed, "seed of the sample sequence (default 1)"));
  scene(app.add_flag("--no-background", o.noBackground, "black background (alpha 0) instead of the environment"));
  scene(app.add_option("--env-rotation", o.envRotation,
                       "turn the environment about +Y by DEG degrees (the lookup for direction d reads the map at "
                       "R_y(-DEG) d; default 0)"));
  scene(app.add_option("--luminance-clamp", o.luminanceClamp, "cap each sample's luminance (0: off, the default)"));
  scene(app.add_flag("--no-normal-maps", o.noNormalMaps,
                     "ignore the materials' normal maps (they are not even opened), to compare with and without"));
  scene(app.add_option("--tint", o.tint,
                       "none (default: the paper's model, the reflection alone) or basecolor (the reflection times "
                       "the material's base colour, factor x texture)"))
      ->transform(CLI::IsMember(kTintNames, CLI::ignore_case));
  scene(app.add_option("--pyramid", o.pyramid,
                       "prefiltered method's pyramid: nodes=N,density=D,tolerance=E,build=auto|cpu|gpu "
                       "(grid nodes per cone half-angle, quadrature nodes per texel, level spacing error; default "
                       "nodes=12,density=1,tolerance=0.0025,build=auto)"));
  scene(app.add_option("--scene", o.sceneFlag,
                       "figure5 or figure6 (the paper's figures, with their own defaults that flags "
                       "override), or what SCENE takes"));
  // After parsing (the option values are stored by then): --scene vs SCENE, then a named scene's defaults.
  CLI::App* self = &app;
  app.final_callback([self, &o, positionalScene] {
    auto given = [self](const std::string& name) {
      const CLI::Option* opt = self->get_option_no_throw(name);
      return opt && opt->count() > 0;
    };
    if (given("--scene")) {
      if (positionalScene && given("scene") && o.scene != o.sceneFlag)
        throw CLI::ValidationError("--scene", "the scene is given twice ('" + o.scene + "' and '" + o.sceneFlag + "')");
      o.scene = o.sceneFlag;
      o.implied.insert("scene");
    }
    applyNamedSceneDefaults(o, given);
  });
}

CLI::IsMember tonemapNames() {
  std::vector<std::string> names(kTonemapNames.begin(), kTonemapNames.end());
  names.push_back("none");  // = clamp
  return CLI::IsMember(names, CLI::ignore_case);
}

std::set<std::string> givenSceneFlags(const CLI::App& app) {
  std::set<std::string> given;
  for (const CLI::Option* opt : app.get_options())
    if (opt->get_group() == kSceneFlagGroup && opt->count() > 0) given.insert(opt->get_name());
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

ShadingSettings shadingFrom(const SceneOptions& o) {
  ShadingSettings s;
  if (o.roughness && !o.checker.empty()) throw InputError{"--roughness and --checker exclude each other"};
  if (o.roughness) {
    checkUnit("--roughness", *o.roughness);
    s.roughnessMode = RoughnessMode::Uniform;
    s.uniformRoughness = *o.roughness;
  }
  if (!o.checker.empty()) {
    auto ab = parseNumbers("--checker", o.checker, 2);
    checkUnit("--checker", ab[0]);
    checkUnit("--checker", ab[1]);
    s.roughnessMode = RoughnessMode::Checker;
    s.checkerA = float(ab[0]);
    s.checkerB = float(ab[1]);
  }
  if (!(std::isfinite(o.checkerScale) && o.checkerScale > 0.0f && o.checkerScale <= 1e6f))
    throw InputError{"--checker-scale: must be a positive number of squares per UV unit"};
  s.checkerScale = o.checkerScale;
  std::optional<uint32_t> method = methodFromName(o.method);
  if (!method) throw InputError{"--method: '" + o.method + "' is not one of " + joinNames(kMethodNames)};
  s.method = *method;
  s.samples = o.samples;
  s.seed = o.seed;
  s.background = !o.noBackground;
  if (!(std::isfinite(o.luminanceClamp) && o.luminanceClamp >= 0.0f))
    throw InputError{"--luminance-clamp: must be a non-negative number (0 = off)"};
  s.luminanceClamp = o.luminanceClamp;
  if (!std::isfinite(o.envRotation) || std::fabs(o.envRotation) > 1e6)
    throw InputError{"--env-rotation: must be a number of degrees in -1e6 .. 1e6"};
  s.envRotationDeg = float(wrapDegrees(o.envRotation));  // wrapped in double first: 3600.5 stays 0.5 exactly
  s.normalMaps = !o.noNormalMaps;
  std::optional<uint32_t> tint = tintFromName(o.tint);
  if (!tint) throw InputError{"--tint: '" + o.tint + "' is not one of " + joinNames(kTintNames)};
  s.tint = *tint;
  return s;
}

SceneContent contentFrom(const ShadingSettings& s) {
  SceneContent c;
  c.normalMaps = s.normalMaps;
  c.baseColor = s.tint == DE_TINT_BASECOLOR;
  return c;
}

DisplaySettings displayFrom(const SceneOptions& o) {
  DisplaySettings d;
  if (!(std::isfinite(o.exposure) && std::fabs(o.exposure) <= 40.0f))
    throw InputError{"--exposure: must be in -40 .. 40 EV"};
  d.exposureEv = o.exposure;
  std::optional<uint32_t> tonemap = tonemapFromName(o.tonemap);
  if (!tonemap) throw InputError{"--tonemap: '" + o.tonemap + "' is not one of " + joinNames(kTonemapNames)};
  d.tonemap = *tonemap;
  return d;
}

PyramidQuality pyramidFrom(const SceneOptions& o) { return parsePyramidQuality(o.pyramid); }

OrbitCamera cameraFrom(const SceneOptions& o, const Scene& scene, double aspect) {
  OrbitCamera cam = defaultCamera(scene);
  if (o.fovYDeg > 0.0) cam.fovYDeg = o.fovYDeg;  // a named scene's lens and aim (app/cli/figures.h)
  cam.target.y += o.targetOffsetY;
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
