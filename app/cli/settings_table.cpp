// settings_table.cpp — the table of settings: one row per setting (what is derived from the rows:
// app/cli/setting_types.cpp).
#include "app/cli/settings_table.h"

#include <limits>
#include <stdexcept>

#include "app/cli/bookmarks.h"
#include "shading_params.h"

namespace diffenv {

namespace {

bool checkerShown(const ViewerSettings& s) { return s.shading.roughnessMode == RoughnessMode::Checker; }
bool splitShown(const ViewerSettings& s) { return s.views.splitView; }
bool errorShown(const ViewerSettings& s) { return s.views.errorView; }
void selectUniform(ViewerSettings& s) { s.shading.roughnessMode = RoughnessMode::Uniform; }
void selectChecker(ViewerSettings& s) { s.shading.roughnessMode = RoughnessMode::Checker; }

constexpr unsigned kScene = kSceneCommands;
constexpr double kInf = std::numeric_limits<double>::infinity();
#define FIELD DIFFENV_FIELD

// ================================================================================================================
// THE TABLE. One row per setting, in the order messages and --help list them (in sections: the scene, the
// roughness, the rest of the shading, the display, the viewer, the kernel views).
//
// How to add a setting: give it a member in the struct it belongs to (ShadingSettings or DisplaySettings in
// renderer/core/settings.h, what the renderer reads; ViewerSettings, ViewSettings or FrameBudget in
// app/cli/settings.h), with its default as the member's initial value; then add ONE row to a section below:
//
//   {.key = "backgroundRoughness",                // in the viewer's settings file and recipes' "settings"
//    .flag = "--background-roughness",            // its flag ("--no-x" for a boolean that the flag turns off)
//    .flagArg = "T",                              // the flag's argument in --help
//    .help = "blur the background as a surface of roughness T (default 0)",
//    .commands = kRender | kViewer,               // the commands that take the flag (kSceneCommands: render,
//                                                 // reference and the viewer; kBench, kCompare)
//    .value = number(FIELD(shading.backgroundRoughness), {0, 1}),        // its type, range, member
//    .widget = panel("display", slider("background roughness", 0, 1, "%.3f"))},  // its control, if any
//
// That is all the flag, the settings file, the recipe, --print-settings and the panel need: the flag is parsed
// and checked by the row, the file and the recipe read and write the key, the flags given override a file, the
// panel draws the widget in its section. Then use the value in the renderer or the shader, add a README line,
// and a test of what it does (app/cli/settings_table_test.cpp already checks every row's reading, writing and
// flag). The types:
//   number(FIELD(m), {lo, hi})        a float; {0, 1e6, true}: open below; {0, kInf}: no top; a third argument
//                                     normalises what is read (wrapDegrees: an angle in (-180, 180])
//   whole(FIELD(m), lo, hi)           an int or uint32_t
//   optionalWhole(FIELD(m), lo, hi)   a std::optional<int>: JSON null and the flag's "none" unset it
//   boolean(FIELD(m))                 a flag without a value that sets true; boolean(FIELD(m), false): --no-x
//   choice(FIELD(m), kNames)          one of the names (an enum, stored as the index; read in any case)
//   text(FIELD(m))                    a path or a name; text(FIELD(m), true): not empty
//   pair(a, b, ",", "A,B")            two of the above as one flag ("--checker A,B"; [a, b] in a timeline)
//   custom({write, read, copy, domain})  any JSON shape (a map of bookmarks per model): the functions say how
// A row without .key is a flag only (--checker, --size: they set keyed rows); one without .flag a file field
// only. Widgets: slider, logSlider, checkbox, combo; panel("section", w) draws it with its section (ui.cpp
// draws the others where it names their key); shownIf(w, predicate) only sometimes. .timeline makes it a field
// of the demo timeline (TimelineField: its key there, a ramp [from, to], added to the viewer's value); .onSet is
// what a flag or the panel also changes when they set it (--roughness: the uniform source).
// ================================================================================================================
std::vector<Setting> sceneRows() {
  return {
      {.key = "model",
       .flag = "scene",
       .flagArg = "SCENE",
       .help = "a .gltf/.glb model, or 'sphere' (default)",
       .commands = kScene,
       .value = text(FIELD(model), true)},
      {.key = "environment",
       .flag = "--env",
       .flagArg = "FILE|NAME",
       .help = "environment: Radiance .hdr or OpenEXR lat-long file, or an installed name (e.g. courtyard); default: "
               "the built-in one",
       .commands = kScene,
       .value = text(FIELD(env))},
      {.key = "cameraIndex",
       .flag = "--camera-index",
       .flagArg = "N",
       .help = "look through the model's own camera N (glTF cameras, from 0, in the order the scene reaches them); "
               "none: the orbit camera (the default)",
       .commands = kScene,
       .value = optionalWhole(FIELD(cameraIndex), 0, 1023)},
      {.flag = "--size",
       .flagArg = "WxH",
       .help = "image size WxH (default 800x600)",
       .commands = kScene,
       .value = pair(whole(FIELD(windowWidth), 1, 16384), whole(FIELD(windowHeight), 1, 16384), "xX", "WxH")},
  };
}

std::vector<Setting> roughnessRows() {
  return {
      {.key = "roughnessSource",
       .value = choice(FIELD(shading.roughnessMode), kRoughnessSourceNames),
       .widget = panel("shading", combo("roughness source"))},
      {.key = "roughness",
       .flag = "--roughness",
       .flagArg = "T",
       .help = "uniform roughness t in [0, 1] everywhere",
       .commands = kScene,
       .value = number(FIELD(shading.uniformRoughness), {0, 1}),
       .widget = panel("shading", slider("roughness", 0, 1, "%.3f")),
       .timeline = {.key = "roughness", .ramp = true},
       .onSet = selectUniform},
      {.flag = "--checker",
       .flagArg = "A,B",
       .help = "checker of two roughness values A,B over the UVs (the paper's fig 5)",
       .commands = kScene,
       .value = pair(number(FIELD(shading.checkerA), {0, 1}), number(FIELD(shading.checkerB), {0, 1}), ",", "A,B"),
       .onSet = selectChecker,
       .excludes = "--roughness"},
      {.key = "checkerA",
       .value = number(FIELD(shading.checkerA), {0, 1}),
       .widget = panel("shading", shownIf(slider("checker A", 0, 1, "%.3f"), checkerShown))},
      {.key = "checkerB",
       .value = number(FIELD(shading.checkerB), {0, 1}),
       .widget = panel("shading", shownIf(slider("checker B", 0, 1, "%.3f"), checkerShown))},
      {.key = "checkerScale",
       .flag = "--checker-scale",
       .flagArg = "S",
       .help = "checker squares per UV unit (default 8)",
       .commands = kScene,
       .value = number(FIELD(shading.checkerScale), {0, 1e6, true}),
       .widget = panel("shading", shownIf(logSlider("checker scale", 0.5, 64, "%.1f"), checkerShown)),
       .timeline = {.key = "checker_scale", .where = TimelineField::Both}},
  };
}

std::vector<Setting> shadingRows() {
  return {
      {.key = "method",
       .flag = "--method",
       .flagArg = "NAME",
       .help = "estimator: paper (default), stratified, filtered, prefiltered",
       .commands = kScene,
       .value = choice(FIELD(shading.method), kMethodNames),
       .widget = panel("shading", combo("estimator")),
       .timeline = {.key = "method"}},
      {.key = "samples",
       .flag = "--samples",
       .flagArg = "N",
       .help = "cone samples per pixel per frame (default 16)",
       .commands = kScene,
       .value = whole(FIELD(shading.samples), 1, 65536),
       .widget = panel("shading", logSlider("samples / pixel", 1, 1024, "%d")),
       .timeline = {.key = "samples"}},
      {.key = "seed",
       .flag = "--seed",
       .flagArg = "S",
       .help = "seed of the sample sequence (default 1)",
       .commands = kScene,
       .value = whole(FIELD(shading.seed), 0, 4294967295ll),
       .timeline = {.key = "seed", .where = TimelineField::Top}},
      {.key = "luminanceClamp",
       .flag = "--luminance-clamp",
       .flagArg = "L",
       .help = "cap each sample's luminance (0: off, the default)",
       .commands = kScene,
       .value = number(FIELD(shading.luminanceClamp), {0, kInf})},
      {.key = "normalMaps",
       .flag = "--no-normal-maps",
       .help = "ignore the materials' normal maps (they are not even opened), to compare with and without",
       .commands = kScene,
       .value = boolean(FIELD(shading.normalMaps), false),
       .widget =
           panel("shading", checkbox("normal maps", "the materials' normal maps (off: the interpolated normals)"))},
      {.key = "tint",
       .flag = "--tint",
       .flagArg = "NAME",
       .help = "none (default: the paper's model, the reflection alone) or basecolor (the reflection times the "
               "material's base colour, factor x texture)",
       .commands = kScene,
       .value = choice(FIELD(shading.tint), kTintNames),
       .widget = panel(
           "shading",
           combo("tint", {"none", "base colour"},
                 "none: the paper's model, the reflection alone; base colour: times the material's base colour"))},
  };
}

std::vector<Setting> displayRows() {
  return {
      {.key = "exposure",
       .flag = "--exposure",
       .flagArg = "EV",
       .help = "exposure in EV for tone-mapped output (default 0)",
       .commands = kScene | kCompare,
       .value = number(FIELD(display.exposureEv), {-40, 40}),
       .widget = panel("display", slider("exposure (EV)", -10, 10, "%.2f"))},
      {.key = "tonemap",
       .flag = "--tonemap",
       .flagArg = "NAME",
       .help = "tone curve: aces, reinhard, clamp, neutral, agx (default aces)",
       .commands = kScene | kBench | kCompare,
       .value = choice(FIELD(display.tonemap), kTonemapNames, {{"none", DE_TONEMAP_CLAMP}}),
       .widget = panel("display", combo("tone mapper"))},
      {.key = "background",
       .flag = "--no-background",
       .help = "black background (alpha 0) instead of the environment",
       .commands = kScene,
       .value = boolean(FIELD(shading.background), false),
       .widget = panel("display", checkbox("background"))},
      {.key = "backgroundRoughness",
       .flag = "--background-roughness",
       .flagArg = "T",
       .help = "blur the background by the paper's kernel at roughness T about the view ray, with the model's "
               "estimator (default 0: sharp)",
       .commands = kScene,
       .value = number(FIELD(shading.backgroundRoughness), {0, 1}),
       .widget = panel("display", slider("background roughness", 0, 1, "%.3f",
                                         "the background blurred by the kernel that shades the model, at roughness T "
                                         "about the view ray (0: sharp)"))},
      {.key = "envRotation",
       .flag = "--env-rotation",
       .flagArg = "DEG",
       .help = "turn the environment about +Y by DEG degrees (the lookup for direction d reads the map at R_y(-DEG) "
               "d; default 0)",
       .commands = kScene | kBench,
       .value = number(FIELD(shading.envRotationDeg), {-1e6, 1e6}, wrapDegrees),
       .widget = panel("display", slider("environment rotation", -180, 180, "%.1f deg",
                                         "about +Y; Shift + left drag in the view turns it too")),
       .timeline = {.key = "env_rotation_deg", .ramp = true, .adds = true}},
  };
}

std::vector<Setting> viewerRows() {
  return {
      {.key = "accumulate", .value = boolean(FIELD(accumulate)), .widget = checkbox("accumulate")},
      {.key = "previewScale",
       .value = number(FIELD(previewScale), {0.1, 1}),
       .widget = slider("preview scale", 0.25, 1, "%.2f", "internal resolution while dragging (1 = off)")},
      {.key = "frameBudget",
       .flag = "--no-frame-budget",
       .help = "viewer: no frame budget (the preview scale while dragging, the chosen estimator always)",
       .commands = kViewer,
       .value = boolean(FIELD(budget.enabled), false),
       .widget = panel("frame budget",
                       checkbox("frame budget",
                                "while the view moves, pick size, samples and estimator to hold the target interval"))},
      // Its flag is the viewer's --frame-target MS|mirror (ViewerOptions: `mirror` is the benchmark's).
      {.key = "frameTargetMs",
       .value = number(FIELD(budget.targetMs), {kMinTargetMs, kMaxTargetMs}),
       .widget = panel("frame budget", logSlider("target (ms)", kMinTargetMs, 200, "%.0f"))},
      {.key = "pinEstimator",
       .flag = "--pin-estimator",
       .help = "viewer: the frame budget keeps the chosen estimator while moving (--method pins it too)",
       .commands = kViewer,
       .value = boolean(FIELD(budget.pinEstimator)),
       .widget = panel("frame budget",
                       checkbox("pin estimator", "keep the chosen estimator while moving (--method pins it too)"))},
      {.key = "showPanel",
       .flag = "--hide-panel",
       .help = "viewer: start with the panel hidden (H toggles it)",
       .commands = kViewer,
       .value = boolean(FIELD(showPanel), false)},
      {.key = "watchFiles",
       .flag = "--no-watch",
       .help = "viewer: do not reload the model (its .gltf/.glb, buffers, textures) and the environment when they "
               "change on disk",
       .commands = kViewer,
       .value = boolean(FIELD(watchFiles), false),
       .widget =
           checkbox("reload files when they change",
                    "the model, its buffers and textures, and the environment; the camera and the settings stay")},
      {.key = "bookmarks", .value = custom(bookmarksCodec())},  // Ctrl+1..9 (app/cli/bookmarks.h)
      {.key = "screenshotScale",
       .flag = "--screenshot-scale",
       .flagArg = "K",
       .help = "viewer: screenshots at K times the window's size per side (the same framing, your estimator "
               "converged at that size; default 1)",
       .commands = kViewer,
       .value = whole(FIELD(screenshotScale), 1, 8),
       .widget = slider("screenshot size", 1, 8, "%dx the window",
                        "P, Shift+P and --screenshot render the view again at this factor per side, for slides")},
      {.key = "windowWidth", .value = whole(FIELD(windowWidth), 64, 16384)},
      {.key = "windowHeight", .value = whole(FIELD(windowHeight), 64, 16384)},
  };
}

// The kernel views (app/viewer/kernel_views.cpp).
std::vector<Setting> viewRows() {
  return {
      {.key = "view",
       .flag = "--view",
       .flagArg = "NAME",
       .help = "shaded (default), or what the kernel is handed at each pixel: roughness (t as grey), cone (the "
               "half-angle t pi/2, a colour map), normal (0.5 n + 0.5), uv",
       .commands = kRender | kViewer,
       .value = choice(FIELD(shading.view), kViewNames),
       .widget = panel("debug view",
                       combo("view", {"shaded", "roughness t", "cone half-angle", "shading normal", "UV"},
                             "what the kernel is handed at each pixel (no estimator runs; the display is the value "
                             "itself: no exposure, no tone curve)"))},
      {.key = "splitView",
       .value = boolean(FIELD(views.splitView)),
       .widget =
           panel("split view",
                 checkbox("split view",
                          "left: the estimator above; right: this one; same camera, same samples; drag the divider"))},
      {.key = "splitMethod",
       .value = choice(FIELD(views.splitMethod), kMethodNames),
       .widget = panel("split view", shownIf(combo("right estimator"), splitShown))},
      {.key = "splitPosition",
       .value = number(FIELD(views.splitPosition), {0.05, 0.95}),
       .widget = panel("split view", shownIf(slider("divider", 0.05, 0.95, "%.2f"), splitShown))},
      {.key = "coneView",
       .value = boolean(FIELD(views.coneView)),
       .widget = panel("cone view", checkbox("cone view (click a pixel)"))},
      {.key = "errorView",
       .value = boolean(FIELD(views.errorView)),
       .widget =
           panel("error view",
                 checkbox("error view",
                          "heat map of the display error against the exact expectation (CPU reference, background)"))},
      {.key = "errorReduction",
       .value = whole(FIELD(views.errorReduction), 2, 16),
       .widget = panel("error view", shownIf(slider("reference 1/k", 2, 16, "1/%d",
                                                    "the reference is computed at 1/k of the window per side"),
                                             errorShown))},
      {.key = "errorOpacity",
       .value = number(FIELD(views.errorOpacity), {0, 1}),
       .widget = panel("error view", shownIf(slider("heat map opacity", 0, 1, "%.2f"), errorShown))},
      {.key = "errorScale",
       .value = number(FIELD(views.errorScale), {0, 1}),
       .widget =
           [] {
             SettingWidget w = panel("error view", shownIf(logSlider("error scale", 0, 1, "%.3f"), errorShown));
             w.zeroFormat = "auto";
             return w;
           }()},
  };
}

std::vector<Setting> makeTable() {
  std::vector<Setting> table;
  for (auto rows : {sceneRows, roughnessRows, shadingRows, displayRows, viewerRows, viewRows})
    for (Setting& row : rows()) table.push_back(std::move(row));
  return table;
}

}  // namespace

std::span<const Setting> settingTable() {
  static const std::vector<Setting> table = makeTable();
  return table;
}

const Setting* findSettingKey(const std::string& key, std::span<const Setting> table) {
  for (const Setting& row : table)
    if (row.key && key == row.key) return &row;
  return nullptr;
}

const Setting* findSettingFlag(const std::string& flag, std::span<const Setting> table) {
  for (const Setting& row : table)
    if (row.flag && flag == row.flag) return &row;
  return nullptr;
}

const Setting& setting(const std::string& key) {
  if (const Setting* row = findSettingKey(key)) return *row;
  throw std::logic_error("no setting '" + key + "' in the table");
}

}  // namespace diffenv
