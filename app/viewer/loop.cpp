// loop.cpp — one iteration per frame: events, loads, hot reload, panel, accumulate, present.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/cli/recipe.h"
#include "app/viewer/cameras.h"
#include "app/viewer/gestures.h"
#include "app/viewer/screenshot.h"
#include "app/viewer/session.h"
#include "app/viewer/ui.h"
#include "renderer/gpu/shader_compiler.h"
#include "renderer/vk/check.h"

namespace diffenv {

namespace fs = std::filesystem;

namespace {

// The pyramid's GPU builder (prefilter.comp, real GPUs) per loop iteration; the CPU builder works on its
// own thread at low priority and never takes time from the loop but for uploading a finished level.
constexpr double kPyramidSliceMs = 8.0;
constexpr double kMovingPyramidSliceMs = 2.0;  // ... while the frame budget holds a moving view
constexpr double kPyramidYield = 1.0;          // still, while the CPU builder works: its time per still frame's time
// Frames that only redraw the panel (the image is done: ImGui's hover and tooltips after an event) come at most
// this often; an event still wakes the loop at once, so the panel answers without delay.
constexpr double kPanelIntervalS = 1.0 / 30.0;

bool sameInputs(const FrameInputs& a, const FrameInputs& b) {
  return a.camera.viewProj == b.camera.viewProj && a.camera.eye == b.camera.eye && a.shading == b.shading;
}

// Accumulation stops here: one frame with accumulation off, exactly --frames K, else when the still view has
// converged (at most kDefaultFrameLimit).
uint32_t frameLimit(const ViewerSession& s) {
  if (!s.settings.accumulate) return 1;
  if (s.options->frames) return s.options->frames;
  return s.still.converged ? std::max(1u, s.still.frames) : kDefaultFrameLimit;
}

std::string nameOf(const std::string& path) {
  if (path == "sphere" || path.empty() || path == "builtin") return path.empty() ? "builtin" : path;
  return fs::path(path).filename().string();
}

std::string absoluteOr(const std::string& p) {
  std::error_code ec;
  if (p == "sphere" || p == "builtin" || !fs::exists(p, ec)) return p;
  fs::path a = fs::absolute(p, ec);
  return ec ? p : a.lexically_normal().string();
}

// What made the image on screen: the settings with the shading actually drawn, the camera, the size.
ShotRecipe recipeOf(const ViewerSession& s, const std::string& image) {
  ShotRecipe rc;
  rc.settings = s.settings;
  if (s.shown) rc.settings.shading = s.shown->shading;
  rc.camera = s.camera;
  rc.width = s.renderer.target.width;
  rc.height = s.renderer.target.height;
  // "Frame the model" (distance 0) written as the distance it framed at, so the recipe's camera is exact.
  if (!(rc.camera->distance > 0.0))
    rc.camera->distance = framingDistance(s.camera.fovYDeg, double(rc.width) / double(std::max(1u, rc.height)));
  rc.frames = s.renderer.accumulated;
  rc.image = std::filesystem::path(image).filename().string();
  rc.device = s.ctx.properties.deviceName;
  return rc;
}

// The image, and beside it its recipe (x.png -> x.json): `diffenv render --settings x.json` renders it again.
// A screenshot size factor K > 1 (--screenshot-scale, the panel): the same view rendered again, headless, at K
// times the target's size per side (the same camera, so the same framing) with the frames the window's mean
// holds, the user's shading (not a preview); then the target goes back to its size and the window's mean
// restarts. The recipe says the larger size, so `render --settings` of it renders the large image again.
void takeScreenshot(ViewerSession& s, const std::string& path, const std::string& ext) {
  const uint32_t k = uint32_t(std::clamp(s.settings.screenshotScale, 1, 8));
  const uint32_t w = s.renderer.target.width, h = s.renderer.target.height;
  Result<std::string> r = Result<std::string>::fail("");
  std::optional<ShotRecipe> recipe;
  try {
    if (k > 1 && s.shown) {
      const uint32_t frames = std::max(1u, s.renderer.accumulated);
      resizeTarget(s.renderer, k * w, k * h);
      renderFrames(s.renderer, FrameInputs{cameraMatrices(s.camera, int(k * w), int(k * h)), s.shown->shading}, frames);
    }
    r = writeScreenshot(s.renderer, path, ext, displayForView(s.settings.display, s.settings.shading.view));
    if (r) recipe = recipeOf(s, *r);
  } catch (const VulkanError& e) {  // the device cannot hold the larger target: said, and the view goes on
    r = Result<std::string>::fail("screenshot at " + std::to_string(k) + "x: " + e.what());
  } catch (const InputError& e) {
    r = Result<std::string>::fail("screenshot at " + std::to_string(k) + "x: " + e.message);
  }
  if (s.renderer.target.width != w || s.renderer.target.height != h) resizeTarget(s.renderer, w, h);
  if (recipe) {
    const std::string json = recipePathFor(*r);
    if (std::string err = saveRecipe(json, *recipe); !err.empty())
      std::fprintf(stderr, "diffenv: warning: %s\n", err.c_str());
  }
  s.status.screenshotFailed = !r;
  s.redrawUntil = std::max(s.redrawUntil, timeNow() + 0.2);
  s.status.screenshotMessage = r ? "saved " + *r + " (+ .json)" : r.error();
  std::fprintf(stderr, "diffenv: %s%s\n",
               r ? "screenshot: " : "screenshot failed: ", r ? r->c_str() : r.error().c_str());
}

void screenshots(ViewerSession& s) {
  if (s.wantPng) takeScreenshot(s, "", "png");
  if (s.wantExr) takeScreenshot(s, "", "exr");
  s.wantPng = s.wantExr = false;
  const ViewerOptions& o = *s.options;
  if (o.screenshot.empty() || s.flagShotDone || !s.shown) return;
  uint32_t need = std::min(o.frames ? o.frames : 1u, frameLimit(s));
  if (s.renderer.accumulated < need || s.status.choice.interactive) return;  // the user's settings, not a preview
  // Prefiltered draws with neighbouring levels or the filtered estimator until its levels are built: wait.
  if (s.settings.shading.method == DE_METHOD_PREFILTERED && !prefilteredExact(s.renderer, s.settings.shading)) return;
  takeScreenshot(s, o.screenshot, "");
  s.flagShotDone = true;
  if (o.quitAfterScreenshot) requestClose(s.window);
}

void handleInput(ViewerSession& s, const WindowInput& in, int fw, int fh, double now) {
  orbit(s.camera, in.orbitDx, in.orbitDy);
  if (in.rotateDx != 0.0) rotateEnvironment(s.settings.shading, in.rotateDx);
  pan(s.camera, in.panDx, in.panDy, fw, fh);
  if (in.scroll != 0.0) {
    zoom(s.camera, in.scroll, fw, fh);
    s.lastScroll = now;
  }
  for (const KeyPress& k : in.keys) {
    if (cameraKey(s, k)) continue;  // C, 1..9, Ctrl+1..9 (app/viewer/cameras.h)
    switch (k.key) {
      case GLFW_KEY_ESCAPE: requestClose(s.window); break;
      case GLFW_KEY_F: frameModel(s.camera, s.home); break;
      case GLFW_KEY_R: s.camera = s.home; break;
      case GLFW_KEY_P: (k.mods & GLFW_MOD_SHIFT ? s.wantExr : s.wantPng) = true; break;
      case GLFW_KEY_H: s.settings.showPanel = !s.settings.showPanel; break;
      case GLFW_KEY_F11: toggleFullscreen(s.window); break;
      default: break;
    }
  }
  for (const std::string& path : in.drops) {
    if (kindOfPath(path) == "model") {
      s.text.modelPath = path;
      requestModel(s.loaders, path);
    } else {
      s.text.envPath = path;
      requestEnvironment(s.loaders, path);
    }
  }
}

// Normal maps or the tint switched on for a model loaded without what they need: load it again, with it
// (once per request: a model whose normal map cannot be read keeps its error and is not retried).
void reloadForContent(ViewerSession& s) {
  const SceneContent want = contentFrom(s.settings.shading);
  s.loaders.content = want;
  const std::string ext = fs::path(s.settings.model).extension().string();
  const bool file = ext == ".gltf" || ext == ".glb" || ext == ".GLTF" || ext == ".GLB";
  if (!file || s.sceneContent.covers(want) || busy(s.loaders, true)) return;
  if (s.contentAsked && s.contentAsked->normalMaps == want.normalMaps && s.contentAsked->baseColor == want.baseColor)
    return;
  s.contentAsked = want;
  requestModel(s.loaders, s.settings.model);
}

void finishLoads(ViewerSession& s) {
  reloadForContent(s);
  if (auto m = takeModel(s.loaders)) {
    s.redrawUntil = std::max(s.redrawUntil, timeNow() + 0.2);  // the panel shows the new name or the error
    std::string error = m->error;
    if (m->value) {
      try {
        setScene(s.renderer, *m->value);
        s.sceneContent = m->value->content;
        s.contentAsked.reset();
        const bool same = m->name == s.settings.model;  // the same file again (more content): same view
        if (!same) s.settings.cameraIndex.reset();      // another model: its own framing first
        s.home = homeCameraFor(s, *m->value, m->name);
        if (!same) s.camera = s.home;
        s.lastChange = timeNow();  // a new model counts as motion for the frame budget
        kernelViewsSetScene(s.views, std::move(*m->value));
        s.settings.model = absoluteOr(m->name);
        s.status.modelName = nameOf(m->name);
        persistSettings(s);
      } catch (const InputError& e) { error = e.message; }
    }
    s.status.modelError = error;
    if (!error.empty())
      std::fprintf(stderr, "diffenv: error: %s (keeping %s)\n", error.c_str(), s.status.modelName.c_str());
  }
  if (auto e = takeEnvironment(s.loaders)) {
    s.redrawUntil = std::max(s.redrawUntil, timeNow() + 0.2);
    std::string error = e->error;
    if (e->value) {
      try {
        setEnvironment(s.renderer, *e->value);
        s.lastChange = timeNow();
        kernelViewsSetEnvironment(s.views, std::move(*e->value));
        s.settings.env = e->name == "builtin" ? "" : absoluteOr(e->name);
        s.status.envName = nameOf(s.settings.env);
        persistSettings(s);
      } catch (const InputError& x) { error = x.message; }
    }
    s.status.envError = error;
    if (!error.empty())
      std::fprintf(stderr, "diffenv: error: %s (keeping %s)\n", error.c_str(), s.status.envName.c_str());
  }
  s.status.loadingModel = busy(s.loaders, true);
  s.status.loadingEnv = busy(s.loaders, false);

  std::string title = windowTitle(s);
  if (title != s.title) setTitle(s.window, s.title = title);
}

void hotReload(ViewerSession& s, double now) {
  std::vector<std::string> changed = pollShaderChanges(s.watch, now);
  if (changed.empty()) return;
  s.redrawUntil = std::max(s.redrawUntil, now + 0.2);  // the new pipeline or the error, on the panel
  Recompiled rc = recompileChanged(s.watch.dir, changed, s.shaders);
  std::string error = rc.error;
  try {
    if (error.empty() && rc.scene) {
      replaceShaders(s.renderer, rc.shaders.scene);
      s.shaders.scene = rc.shaders.scene;
    }
    if (error.empty() && rc.present) {
      replacePresentShaders(s.ctx, s.presenter, rc.shaders.present);
      s.shaders.present = rc.shaders.present;
    }
  } catch (const VulkanError& e) { error = std::string("pipeline rebuild failed, keeping the old one: ") + e.what(); }
  for (const std::string& name : rc.ignored)
    std::fprintf(stderr, "diffenv: shader reload: %s is not hot-reloaded (restart the viewer to use it)\n",
                 name.c_str());
  if (!error.empty()) {
    s.status.shaderFailed = true;
    s.status.shaderMessage = firstLines(error, 8);
    std::fprintf(stderr, "diffenv: shader reload failed: %s\n", s.status.shaderMessage.c_str());
  } else if (rc.scene || rc.present) {
    s.status.shaderFailed = false;
    s.status.shaderMessage = "reloaded " + changed.front() +
                             (changed.size() > 1 ? " and " + std::to_string(changed.size() - 1) + " more" : "");
    std::fprintf(stderr, "diffenv: shaders reloaded (%s)\n", changed.front().c_str());
  }
}

void applyRequests(ViewerSession& s, const UiRequests& req) {
  if (!req.openModel.empty()) requestModel(s.loaders, req.openModel);
  if (!req.openEnv.empty()) requestEnvironment(s.loaders, req.openEnv);
  s.wantPng = s.wantPng || req.screenshotPng;
  s.wantExr = s.wantExr || req.screenshotExr;
  if (req.frameModel) frameModel(s.camera, s.home);
  if (req.resetCamera) s.camera = s.home;
}

// One submission: the renderer (a whole frame or one band of it) and, when it presents, the tone-map pass
// and the panel into a swapchain image.
struct Submission {
  bool render = false, restart = false, present = true;
  std::pair<uint32_t, uint32_t> rows{0, UINT32_MAX};  // the band of the frame it draws
};

// Records and submits one submission; returns whether it was submitted (an out-of-date swapchain skips a
// presenting one). The GPU stamps split it into render, tone map and overlay.
bool drawFrame(ViewerSession& s, const FrameInputs& in, const Submission& sub, FrameRecord& rec) {
  uint32_t image = 0;
  double t = timeNow();
  const bool acquired = !sub.present || acquireImage(s.ctx, s.presenter, image);
  const double acquiredAt = timeNow();
  rec.waitMs += (acquiredAt - t) * 1000.0;
  if (!acquired) return false;
  VkCommandBuffer cmd = beginFrameCommands(s.ctx, s.presenter);
  gpuTimerBegin(s.timer, cmd);
  if (sub.render) {
    updateFrameParams(s.renderer, in);
    recordFrame(s.renderer, cmd, sub.restart, sub.rows.first, sub.rows.second);
    s.shown = in;
  }
  gpuTimerStamp(s.timer, cmd, kStampRender);
  if (sub.present) {
    const DisplaySettings display =
        displayForView(s.settings.display, s.settings.shading.view);  // a debug view: values
    recordPresentPass(s.ctx, s.presenter, s.renderer.target.color, image, display, [&](VkCommandBuffer c) {
      gpuTimerStamp(s.timer, c, kStampTonemap);
      imguiRecord(c);
      gpuTimerStamp(s.timer, c, kStampOverlay);
    });
  } else {
    gpuTimerStamp(s.timer, cmd, kStampTonemap);
    gpuTimerStamp(s.timer, cmd, kStampOverlay);
  }
  t = timeNow();
  rec.recordMs += (t - acquiredAt) * 1000.0;
  if (sub.present) submitAndPresent(s.ctx, s.presenter, image);
  else submitWithoutPresent(s.ctx, s.presenter);
  rec.presentMs = (timeNow() - t) * 1000.0;
  return true;
}

// What a still band's time per row depends on: the estimator, its samples, the target's size, and for
// prefiltered whether it is the first frame (one lookup) or a later one (the corrected estimator).
struct BandKey {
  uint32_t method = UINT32_MAX, samples = 0, width = 0, height = 0;
  bool first = false;
  bool operator==(const BandKey&) const = default;
};

// What the loop carries from one iteration to the next.
struct FrameLoop {
  VkExtent2D requested{};          // the framebuffer size the swapchain was made for
  std::optional<FrameInputs> key;  // camera + shading at full size: what "changed" means
  bool lastRendered = false;
  bool owedRestart = false;            // a change whose frame was not drawn (out-of-date swapchain)
  double nextReport = 5.0;             // --verbose: frame statistics every 5 s
  std::optional<RenderChoice> drawn;   // what the running mean holds (size, estimator, samples)
  FrameRecord rec;                     // this iteration's submission, step by step
  std::optional<FrameRecord> pending;  // the submission whose GPU times the next fence brings
  double lastPresent = -1.0;           // when the last frame was presented (< 0: after a pause)
  // A still frame drawn in bands: how many of its bands are drawn (0: between frames), the row the next one
  // starts at, and each row's time as the bands of that kind measured it (what the next band's size comes from).
  uint32_t band = 0, row = 0;
  BandKey inFlightBand, measuredBand;  // what the band in flight / the measurements drew
  RowCosts rowCosts;                   // measuredBand's, row by row
  // Restarted frames abandoned after their first band since a frame last completed: inputs that change at
  // every iteration (a drag with the budget off, --demo's clock) would otherwise never complete a frame.
  uint32_t unfinishedRestarts = 0;
  uint32_t bandFrames = 0;           // the mean's frames while a frame's bands are drawn (any other count restarts)
  bool resting = false;              // nothing to draw: the loop waits for events (no GPU work, near-zero CPU)
  double restedAt = 0.0;             // since when (an input event after it wakes the loop up)
  double yieldS = 0.0;               // before the next still frame, an event wait that leaves the cores to the pyramid
  bool panelOnly = false;            // the image is done, the loop only redraws the panel: paced (kPanelIntervalS)
  DisplaySettings presentedDisplay;  // what the last present tone-mapped with
  bool pyramidBuilding = true;       // -v: the pyramid's report once the worker is done
};

// Recreates the swapchain when it is stale or the framebuffer changed size; false when the surface has
// no size right now (nothing to draw this iteration).
bool keepSwapchainCurrent(ViewerSession& s, FrameLoop& loop, VkExtent2D fb) {
  if (!s.presenter.stale && fb.width == loop.requested.width && fb.height == loop.requested.height) return true;
  if (!recreateSwapchain(s.ctx, s.presenter, fb)) return false;
  loop.requested = fb;
  imguiSwapchainChanged(s.imgui, s.presenter);
  if (s.options->verbose)
    std::fprintf(stderr, "diffenv: viewer: swapchain %ux%u\n", s.presenter.swapchain.extent.width,
                 s.presenter.swapchain.extent.height);
  return true;
}

// The panel, drawn from last frame's numbers, and the overlays; its edits count for this frame. Returns
// whether a widget is being dragged or edited (a gesture, like a camera drag).
bool drawUi(ViewerSession& s) {
  s.status.accumulated = s.renderer.accumulated;
  s.status.frameLimit = frameLimit(s);
  imguiNewFrame();
  UiRequests req;
  if (s.settings.showPanel) req = drawPanel(s.settings, s.status, s.text);
  drawKernelViews(s);  // split, cone and error views: their panel section and overlays
  drawWatchPanel(s);   // app/viewer/watch.h
  drawCameraPanel(s);  // app/viewer/cameras.h
  for (int i = 0; i < 2; ++i) s.window.panelMin[i] = req.panelMin[i], s.window.panelMax[i] = req.panelMax[i];
  drawViewerOverlays(s);  // demo captions, figure labels
  const bool uiActive = ImGui::IsAnyItemActive();
  ImGui::Render();
  applyRequests(s, req);
  return uiActive;
}

VkExtent2D scaled(VkExtent2D full, float scale) {
  return {std::max(1u, uint32_t(float(full.width) * scale + 0.5f)),
          std::max(1u, uint32_t(float(full.height) * scale + 0.5f))};
}

// What the next frame draws: the frame budget's choice while the view moves (or the preview scale
// while dragging with the budget off), the user's settings at full size when still.
RenderChoice chooseFrame(ViewerSession& s, VkExtent2D full, bool gesture, double now) {
  const ShadingSettings& user = s.settings.shading;
  const double fullMp = double(full.width) * double(full.height) * 1e-6;
  RenderChoice c;
  if (s.settings.budget.enabled) {
    const bool moving = gesture || now - s.lastChange < kMotionHoldS;
    c = budgetChoose(s.budget, s.settings.budget, user, moving, fullMp, prefilteredCovers(s.renderer, user));
    s.status.predictedMs = c.interactive ? float(budgetPredictMs(s.budget, c, fullMp)) : 0.0f;
  } else {
    const bool preview = gesture && now - s.lastChange < 0.3 && s.settings.previewScale < 0.999f;
    c = RenderChoice{preview ? s.settings.previewScale : 1.0f, user.method, std::max(1u, user.samples), false};
  }
  s.status.preview = c.scale < 0.999f;
  s.status.choice = c;
  return c;
}

// The prefiltered pyramid: while the view is still, the levels of the t the user's shading shows (whichever
// estimator draws it: the next motion finds them ready, and a prefiltered still view exact); while it
// moves, the levels asked for last stay (a slider's every t is not asked for in turn: the levels of every
// t, built in the background, cover it; so does the demo's sweep). Then whatever the builder has finished
// goes up to the GPU.
void feedPyramid(ViewerSession& s, bool moving) {
  if (!moving) requestPrefiltered(s.renderer, s.settings.shading);
  stepPyramid(s.renderer, moving ? kMovingPyramidSliceMs : kPyramidSliceMs);
}

// --verbose: the median frame time every 5 s.
void reportFrameTimes(ViewerSession& s, FrameLoop& loop, VkExtent2D target, double now) {
  if (!s.options->verbose || now < loop.nextReport || s.status.frameMs.empty()) return;
  loop.nextReport = now + 5.0;
  std::vector<float> v = s.status.frameMs;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  std::fprintf(
      stderr, "diffenv: viewer: %ux%u%s frame %.1f ms (median of %zu), GPU %.1f ms, %u frames accumulated%s%s\n",
      target.width, target.height, s.status.preview ? " (preview)" : "", v[v.size() / 2], v.size(), s.status.gpuMs,
      s.renderer.accumulated, s.status.convergence.empty() ? "" : "; ", s.status.convergence.c_str());
}

// What the next submission draws, decided from the inputs and the frame budget.
struct FramePlan {
  VkExtent2D full{}, target{};
  RenderChoice choice;
  FrameInputs in;
  Submission sub;
  bool lastBand = true;  // the submission completes its frame
};

// Since the last input event (ImGui's hover and tooltips need frames for a while after it).
bool uiRecent(const ViewerSession& s, double now) { return now - s.window.lastEvent < 0.5; }

FrameInputs fullInputs(const ViewerSession& s, VkExtent2D full) {
  return FrameInputs{cameraMatrices(s.camera, int(full.width), int(full.height)), s.settings.shading};
}

// Restarts the running mean on any change of camera or shading (or of what the frame budget draws),
// accumulates otherwise up to the frame limit (or convergence); a still frame heavier than half the target
// interval is drawn in bands, presented when its last band is done (or with each one while the panel is in
// use).
FramePlan planFrame(ViewerSession& s, FrameLoop& loop, const WindowInput& input, double now, bool uiActive) {
  FramePlan p;
  p.full = s.presenter.swapchain.extent;
  const FrameInputs k = fullInputs(s, p.full);
  const bool changed = !loop.key || !sameInputs(k, *loop.key);
  if (changed && loop.key) s.lastChange = now;  // the first frame is no motion
  loop.key = k;
  const bool gesture = input.dragging || now - s.lastScroll < 0.3 || uiActive;
  p.choice = chooseFrame(s, p.full, gesture, now);
  feedPyramid(s, gesture || now - s.lastChange < kMotionHoldS);
  p.target = scaled(p.full, p.choice.scale);
  if (p.target.width != s.renderer.target.width || p.target.height != s.renderer.target.height)
    resizeTarget(s.renderer, p.target.width, p.target.height);
  s.status.targetWidth = p.target.width;
  s.status.targetHeight = p.target.height;
  ShadingSettings shading = s.settings.shading;
  shading.method = p.choice.method;
  shading.samples = p.choice.samples;
  p.in = FrameInputs{cameraMatrices(s.camera, int(p.target.width), int(p.target.height)), shading};
  const bool newChoice = !loop.drawn || !(*loop.drawn == p.choice);
  Submission& sub = p.sub;
  // Between frames a mean of 0 frames restarts (a resize, a load, a new level: the renderer says so); in
  // the middle of a frame drawn in bands, any change of its frame count does.
  const uint32_t n = s.renderer.accumulated;
  const bool reset = loop.band == 0 ? n == 0 : n != loop.bandFrames;
  sub.restart = changed || newChoice || loop.owedRestart || reset || !s.shown;
  if (sub.restart) loop.band = 0, loop.row = 0;  // the rest of a frame under way is abandoned
  sub.render = sub.restart || loop.band > 0 || s.renderer.accumulated < frameLimit(s);
  if (sub.render) {
    const bool pre = p.choice.method == DE_METHOD_PREFILTERED;
    const BandKey key{p.choice.method, p.choice.samples, p.target.width, p.target.height,
                      pre && (sub.restart || n == 0)};
    static const RowCosts kNothingMeasured;
    // Whole: a moving frame (the budget sized it), or, where nothing sizes frames (--demo, the budget off), a
    // restart right after an abandoned one. With the budget on, restarts in a row (loads, new levels) keep
    // their bands: a whole still frame would hold the GPU against the next grab.
    const bool unsized = s.driver || !s.settings.budget.enabled;
    const bool whole = p.choice.interactive || (sub.restart && loop.unfinishedRestarts > 0 && unsized);
    const BandPlan band = nextBand(loop.band > 0 ? loop.row : 0, sub.restart, whole,
                                   key == loop.measuredBand ? loop.rowCosts : kNothingMeasured,
                                   s.settings.budget.targetMs, p.target.height);
    sub.rows = {band.begin, band.end};
    p.lastBand = band.last;
    loop.inFlightBand = key;
  }
  sub.present = !sub.render || p.lastBand || uiRecent(s, now);
  return p;
}

// The submission's record: what it drew and when it was presented (the benchmark's row, the budget's
// measurement once its GPU times are in).
void recordSubmission(ViewerSession& s, FrameLoop& loop, const FramePlan& p, bool rendered) {
  FrameRecord& rec = loop.rec;
  const double at = timeNow();
  rec.presented = p.sub.present;
  if (p.sub.present) {
    rec.timeMs = at * 1000.0;
    rec.intervalMs = loop.lastPresent >= 0.0 ? (at - loop.lastPresent) * 1000.0 : 0.0;
    loop.lastPresent = at;
  }
  rec.width = p.target.width;
  rec.windowWidth = p.full.width;
  rec.height = p.target.height;
  rec.firstRow = rendered ? p.sub.rows.first : 0;
  rec.rows = rendered ? std::min(p.sub.rows.second, p.target.height) - p.sub.rows.first : 0;
  rec.method = rendered ? s.renderer.method : (loop.drawn ? loop.drawn->method : p.choice.method);
  rec.samples = p.choice.samples;
  rec.accumulated = s.renderer.accumulated;
  rec.interactive = p.choice.interactive;
  rec.restart = rendered && p.sub.restart;
  rec.rendered = rendered;
  rec.overlayRedrawn = p.sub.present;
  loop.pending = rec;
}

// Draws and submits what planFrame chose; then decides whether the next iteration may rest or yield.
// After a submission: the bands' progress, the frame history and -v's report.
void noteSubmission(ViewerSession& s, FrameLoop& loop, const FramePlan& p, bool submitted, double now) {
  const bool rendered = submitted && p.sub.render;
  loop.owedRestart = p.sub.restart && !rendered;
  if (rendered) {
    loop.drawn = p.choice;
    if (p.sub.restart) restartStillView(s.still, now);
    if (loop.band == 0) loop.bandFrames = s.renderer.accumulated;  // the frame the next bands continue
    loop.band = p.lastBand ? 0 : loop.band + 1;
    loop.row = p.lastBand ? 0 : p.sub.rows.second;
    loop.unfinishedRestarts = p.lastBand ? 0 : loop.unfinishedRestarts + (p.sub.restart ? 1u : 0u);
  }
  if (rendered && p.lastBand) {
    if (loop.lastRendered) pushHistory(s.status.frameMs, float((now - s.lastFrameTime) * 1000.0));
    s.lastFrameTime = now;
    reportFrameTimes(s, loop, p.target, now);
    loop.lastRendered = true;
  } else if (submitted && !p.sub.render) {
    loop.lastRendered = false;  // a panel-only frame: no frame interval across it
  }
  if (submitted && p.sub.present) loop.presentedDisplay = s.settings.display;
  if (submitted) recordSubmission(s, loop, p, rendered);
}

// Whether the next iteration rests (nothing left to draw: it waits for events) or, after a still frame
// while the pyramid's CPU builder works, yields: the worker runs at low priority and gets as long after
// each still frame (not each band) as the frame takes (an event ends the wait at once), so that the levels
// of every t are there soon after a load, before a slider needs them, and the still view still refines.
// With --frames K, a screenshot's K frames come first.
void decideWait(ViewerSession& s, FrameLoop& loop, const FramePlan& p, bool rendered, double now) {
  const bool more = loop.band > 0 || s.renderer.accumulated < frameLimit(s);
  const bool building = more && rendered && p.lastBand && !p.choice.interactive && !s.options->frames &&
                        s.renderer.pyramid.builder == PyramidBuilder::Cpu && pyramidBusy(s.renderer) &&
                        now - s.lastChange > kMotionHoldS;
  const double fullMp = double(p.full.width) * double(p.full.height) * 1e-6;
  const double frameS = budgetPredictRenderMs(s.budget, p.choice, fullMp) * 1e-3;
  loop.yieldS = building ? std::clamp(kPyramidYield * frameS, 0.01, 0.15) : 0.0;
  const bool pendingShot = !s.options->screenshot.empty() && !s.flagShotDone;
  const bool loading = busy(s.loaders, true) || busy(s.loaders, false);
  const bool wasResting = loop.resting;
  // A driven viewer (--demo) never rests: its script and its text over the image move on by the clock. Nor
  // does one whose last frame is the budget's preview for motion: the still frame at the user's settings
  // comes first (a preview mean of K frames would otherwise count as done).
  const bool imageDone =
      !more && !pendingShot && !loading && !s.settings.views.errorView && !s.driver && !p.choice.interactive;
  loop.resting = imageDone && !uiRecent(s, now) && now >= s.redrawUntil;
  if (loop.resting && !wasResting) loop.restedAt = now;
  loop.panelOnly = imageDone && !loop.resting;
}

// Draws and submits what planFrame chose; then decides whether the next iteration may rest or yield.
void drawAndPresent(ViewerSession& s, FrameLoop& loop, const WindowInput& input, double now, bool uiActive) {
  const FramePlan p = planFrame(s, loop, input, now, uiActive);
  FrameRecord& rec = loop.rec;
  rec.appMs += (timeNow() - now) * 1000.0 - rec.uiMs;  // the choice, the pyramid's upload and a resize
  const bool submitted = drawFrame(s, p.in, p.sub, rec);
  noteSubmission(s, loop, p, submitted, now);
  decideWait(s, loop, p, submitted && p.sub.render, now);
}

// After the fence of the submission made last: its GPU times complete its record, which the frame budget
// learns from (rendered ones) and the benchmark writes (presented ones).
void finishRecord(ViewerSession& s, FrameLoop& loop, const GpuTimes& gpu) {
  if (!loop.pending) return;
  FrameRecord f = *loop.pending;
  loop.pending.reset();
  f.gpu = gpu;
  // The panel's GPU figure: the renderer's part of the last rendered frame (a panel-only frame leaves it).
  if (f.rendered && gpu.render >= 0.0) s.status.gpuMs = float(gpu.render);
  if (f.rendered && !f.interactive && f.rows > 0 && gpu.render > 0.0) {  // the next still band's size
    if (!(loop.measuredBand == loop.inFlightBand)) loop.rowCosts = {};
    loop.measuredBand = loop.inFlightBand;
    measureBand(loop.rowCosts, f.height, f.firstRow, f.firstRow + f.rows, gpu.render);
  }
  if (f.rendered && gpu.render > 0.0) {
    RenderChoice drawn{float(f.width) / float(std::max(1u, s.presenter.swapchain.extent.width)), f.method, f.samples,
                       f.interactive};
    budgetObserve(s.budget, drawn, double(f.width) * double(f.rows) * 1e-6, gpu.render, f.intervalMs);
  }
  if (s.bench && f.presented) benchRecord(*s.bench, f, f.timeMs * 1e-3);
}

// How long a resting loop may wait for events: until the next timer that must still run (the shader
// watch's poll, a load, the pyramid's worker, the benchmark's script), each of which also wakes it.
double restTimeout(const ViewerSession& s, double now) {
  double t = 1.0;
  if (!s.watch.dir.empty()) t = std::min(t, std::max(0.0, s.watch.nextPoll - now) + 1e-3);
  if (busy(s.loaders, true) || busy(s.loaders, false) || pyramidBusy(s.renderer)) t = std::min(t, 0.25);
  if (s.bench) t = std::min(t, benchNextEvent(*s.bench, now));
  return std::max(t, 0.0);
}

// Waits for events up to `seconds` (the benchmark's next scripted input ends it sooner).
void waitAtMost(const ViewerSession& s, double seconds, double now) {
  glfwWaitEventsTimeout(s.bench ? std::min(seconds, benchNextEvent(*s.bench, now)) : seconds);
}

// Polls, or waits: resting (nothing to draw), or leaving the cores to the pyramid's worker for a moment.
void waitForEvents(ViewerSession& s, FrameLoop& loop, double now) {
  if (loop.resting) {
    glfwWaitEventsTimeout(restTimeout(s, now));
    loop.lastPresent = -1.0;  // a pause is no frame interval
  } else if (loop.yieldS > 0.0) {
    waitAtMost(s, loop.yieldS, now);
  } else if (loop.panelOnly && loop.lastPresent >= 0.0 && now < loop.lastPresent + kPanelIntervalS) {
    waitAtMost(s, loop.lastPresent + kPanelIntervalS - now, now);
  } else {
    glfwPollEvents();
  }
}

// A resting loop draws again only for a reason: an input event since it rested, a change of camera,
// shading or display (the benchmark's script sets them directly), a restarted mean (a load, a reload, a
// new pyramid level), a screenshot, a redraw asked for (a message on the panel).
bool restingStill(const ViewerSession& s, const FrameLoop& loop, const WindowInput& input, double now) {
  if (!loop.resting || input.any() || input.dragging) return false;
  if (s.window.lastEvent > loop.restedAt || now < s.redrawUntil || s.wantPng || s.wantExr) return false;
  if (s.renderer.accumulated == 0 || !s.shown || s.presenter.stale) return false;
  if (!loop.key || !sameInputs(fullInputs(s, s.presenter.swapchain.extent), *loop.key)) return false;
  if (!(s.settings.display == loop.presentedDisplay)) return false;
  return s.renderer.accumulated >= frameLimit(s);
}

// At the top of an iteration, no frame in flight: the error view's and the still view's readbacks (never in
// the middle of a frame drawn in bands: its rows are from two frames), the screenshots.
void betweenFrames(ViewerSession& s, FrameLoop& loop, double now) {
  if (loop.band > 0) return;
  updateKernelViews(s, now);
  const bool judged = s.settings.accumulate && !s.options->frames && loop.drawn && !loop.drawn->interactive;
  if (judged) updateStillView(s.still, s.renderer, s.settings.display, std::max(1u, s.settings.shading.samples), now);
  s.status.converged = judged && s.still.converged;
  s.status.convergence =
      judged
          ? convergenceLine(s.still.converged, s.still.converged ? s.still.frames : s.renderer.accumulated,
                            std::max(1u, s.settings.shading.samples), s.still.seconds, s.still.estimate, s.still.tested)
          : std::string();
  if (s.still.converged && !s.still.reported && s.options->verbose)
    std::fprintf(stderr, "diffenv: viewer: %s; resting\n", s.status.convergence.c_str());
  s.still.reported = s.still.converged;
  const bool building = pyramidBusy(s.renderer);
  if (s.options->verbose && loop.pyramidBuilding && !building)
    std::fprintf(stderr, "diffenv: viewer: %s\n", pyramidReport(s.renderer).c_str());
  loop.pyramidBuilding = building;
  screenshots(s);
}

}  // namespace

void runFrameLoop(ViewerSession& s) {
  FrameLoop loop;
  loop.requested = s.presenter.swapchain.extent;
  while (!shouldClose(s.window)) {
    double t = timeNow();
    LoopProbe probe;  // the benchmark's view of this iteration (a grab's path)
    if (loop.pending) {
      probe.inFlight = true;
      probe.inFlightPresented = loop.pending->presented;
      probe.inFlightRows = loop.pending->rows;
      probe.height = loop.pending->height;
    }
    waitFrame(s.ctx, s.presenter);
    FrameRecord& rec = loop.rec;
    rec = FrameRecord{};
    rec.waitMs = (timeNow() - t) * 1000.0;
    const GpuTimes gpu = gpuTimerRead(s.ctx, s.timer);
    probe.fenceMs = rec.waitMs;
    probe.inFlightGpuMs = gpu.render;
    finishRecord(s, loop, gpu);
    t = timeNow();
    if (s.bench && benchBetweenFrames(*s.bench, s, timeNow())) {
      loop.lastPresent = -1.0;  // no interval across the mirror frames or a capture
      loop.band = 0;            // the mirror frames drew into the target: a frame in bands starts again
    }
    betweenFrames(s, loop, timeNow());
    probe.betweenMs = (timeNow() - t) * 1000.0;
    if (shouldClose(s.window)) break;
    releaseHeldKeys(s.window);
    if (s.bench) benchInject(*s.bench, s, timeNow(), probe);
    t = timeNow();
    waitForEvents(s, loop, t);
    // A script input that fell due during the wait counts now, as a window event would have ended it.
    if (s.bench) benchInject(*s.bench, s, timeNow(), LoopProbe{});
    const double now = timeNow();
    rec.eventsMs = (now - t) * 1000.0;

    int fw = 0, fh = 0;
    framebufferSize(s.window, fw, fh);
    if (fw <= 0 || fh <= 0 || iconified(s.window)) {  // minimised: no swapchain of zero size, just wait
      takeInput(s.window);
      glfwWaitEventsTimeout(0.5);
      loop.lastPresent = -1.0;
      continue;
    }
    WindowInput input = takeInput(s.window);
    handleInput(s, input, fw, fh, now);
    if (s.driver) driveViewer(s, input, now);  // --demo: pauses on input, else sets camera, shading, environment
    finishLoads(s);
    hotReload(s, now);
    followFiles(s, now);  // the model's and the environment's files (app/viewer/watch.h)
    if (!keepSwapchainCurrent(s, loop, VkExtent2D{uint32_t(fw), uint32_t(fh)})) {
      glfwWaitEventsTimeout(0.1);  // the surface is 0x0 right now: wait for it
      loop.lastPresent = -1.0;
      continue;
    }
    if (restingStill(s, loop, input, now)) continue;  // nothing changed: no frame, no panel
    t = timeNow();
    const bool uiActive = drawUi(s);
    rec.uiMs = (timeNow() - t) * 1000.0;
    drawAndPresent(s, loop, input, now, uiActive);
  }
  // The last submission's times (the benchmark's last row).
  waitFrame(s.ctx, s.presenter);
  finishRecord(s, loop, gpuTimerRead(s.ctx, s.timer));
}

std::string windowTitle(const ViewerSession& s) { return "diffenv - " + s.status.modelName + " - " + s.status.envName; }

void persistSettings(ViewerSession& s) {
  if (s.settingsPath.empty()) return;
  std::string err = saveSettingsFile(s.settingsPath, s.settings);
  if (!err.empty()) std::fprintf(stderr, "diffenv: warning: %s\n", err.c_str());
}

}  // namespace diffenv
