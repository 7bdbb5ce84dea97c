// loop.cpp — one iteration per frame: events, loads, hot reload, panel, accumulate, present.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/cli/recipe.h"
#include "app/viewer/gestures.h"
#include "app/viewer/screenshot.h"
#include "app/viewer/session.h"
#include "app/viewer/ui.h"
#include "renderer/gpu/shader_compiler.h"
#include "renderer/vk/check.h"

namespace diffenv {

namespace fs = std::filesystem;

namespace {

constexpr double kPyramidSliceMs = 30.0;        // the prefiltered pyramid's build per frame loop iteration
constexpr double kMovingPyramidSliceMs = 10.0;  // ... while the frame budget holds a moving view

bool sameInputs(const FrameInputs& a, const FrameInputs& b) {
  return a.camera.viewProj == b.camera.viewProj && a.camera.eye == b.camera.eye && a.shading == b.shading;
}

uint32_t frameLimit(const ViewerSession& s) {
  if (!s.settings.accumulate) return 1;
  return s.options->frames ? s.options->frames : kDefaultFrameLimit;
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
  if (s.settings.shading.method == DE_METHOD_PREFILTERED && !prefilteredReady(s.renderer)) return;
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
    std::string error = m->error;
    if (m->value) {
      try {
        setScene(s.renderer, *m->value);
        s.sceneContent = m->value->content;
        s.contentAsked.reset();
        const bool same = m->name == s.settings.model;  // the same file again (more content): same view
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

// Records and presents one frame; returns whether it was presented. `render`: the renderer draws (false:
// only the panel changed). The GPU stamps split the frame into render, tone map and overlay.
bool drawFrame(ViewerSession& s, const FrameInputs& in, bool restart, bool render, FrameRecord& rec) {
  uint32_t image = 0;
  double t = timeNow();
  const bool acquired = acquireImage(s.ctx, s.presenter, image);
  const double acquiredAt = timeNow();
  rec.waitMs += (acquiredAt - t) * 1000.0;
  if (!acquired) return false;
  VkCommandBuffer cmd = beginFrameCommands(s.ctx, s.presenter);
  gpuTimerBegin(s.timer, cmd);
  if (render) {
    updateFrameParams(s.renderer, in);
    recordFrame(s.renderer, cmd, restart);
    s.shown = in;
  }
  gpuTimerStamp(s.timer, cmd, kStampRender);
  const DisplaySettings display = displayForView(s.settings.display, s.settings.shading.view);  // a debug view: values
  recordPresentPass(s.ctx, s.presenter, s.renderer.target.color, image, display, [&](VkCommandBuffer c) {
    gpuTimerStamp(s.timer, c, kStampTonemap);
    imguiRecord(c);
    gpuTimerStamp(s.timer, c, kStampOverlay);
  });
  t = timeNow();
  rec.recordMs += (t - acquiredAt) * 1000.0;
  submitAndPresent(s.ctx, s.presenter, image);
  rec.presentMs = (timeNow() - t) * 1000.0;
  return true;
}

// What the loop carries from one iteration to the next.
struct FrameLoop {
  VkExtent2D requested{};          // the framebuffer size the swapchain was made for
  std::optional<FrameInputs> key;  // camera + shading at full size: what "changed" means
  bool idle = false, lastRendered = false;
  bool owedRestart = false;            // a change whose frame was not drawn (out-of-date swapchain)
  double nextReport = 5.0;             // --verbose: frame statistics every 5 s
  std::optional<RenderChoice> drawn;   // what the running mean holds (size, estimator, samples)
  FrameRecord rec;                     // this iteration's frame, step by step
  std::optional<FrameRecord> pending;  // the presented frame whose GPU times the next fence brings
  double lastPresent = -1.0;           // when the last frame was presented (< 0: after a pause)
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
    c = budgetChoose(s.budget, s.settings.budget, user, moving, fullMp, prefilteredReady(s.renderer));
    s.status.predictedMs = c.interactive ? float(budgetPredictMs(s.budget, c, fullMp)) : 0.0f;
  } else {
    const bool preview = gesture && now - s.lastChange < 0.3 && s.settings.previewScale < 0.999f;
    c = RenderChoice{preview ? s.settings.previewScale : 1.0f, user.method, std::max(1u, user.samples), false};
  }
  s.status.preview = c.scale < 0.999f;
  s.status.choice = c;
  return c;
}

// While the view is still and the budget may switch estimators, a short slice of the prefiltered
// pyramid per frame, so that the next motion finds it ready (the viewer never waits for it whole).
void buildPyramidWhenStill(ViewerSession& s, const RenderChoice& c) {
  const FrameBudget& b = s.settings.budget;
  if (!b.enabled || b.pinEstimator || c.interactive) return;
  if (s.settings.shading.method == DE_METHOD_PREFILTERED) return;  // drawAndPresent builds it
  ShadingSettings pre = s.settings.shading;                        // the levels the user's shading would show
  pre.method = DE_METHOD_PREFILTERED;
  requestPyramid(s.renderer, pyramidNeedsFor(s.renderer, pre));
  if (!prefilteredReady(s.renderer)) stepPyramid(s.renderer, kMovingPyramidSliceMs);
}

// --verbose: the median frame time every 5 s.
void reportFrameTimes(ViewerSession& s, FrameLoop& loop, VkExtent2D target, double now) {
  if (!s.options->verbose || now < loop.nextReport || s.status.frameMs.empty()) return;
  loop.nextReport = now + 5.0;
  std::vector<float> v = s.status.frameMs;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  std::fprintf(stderr, "diffenv: viewer: %ux%u%s frame %.1f ms (median of %zu), GPU %.1f ms, %u frames accumulated\n",
               target.width, target.height, s.status.preview ? " (preview)" : "", v[v.size() / 2], v.size(),
               s.status.gpuMs, s.renderer.accumulated);
}

// Restarts the running mean on any change of camera or shading (or of what the frame budget draws),
// accumulates otherwise (up to the frame limit), draws and presents; then decides whether the next
// iteration may sleep.
void drawAndPresent(ViewerSession& s, FrameLoop& loop, const WindowInput& input, double now, bool uiActive) {
  const VkExtent2D full = s.presenter.swapchain.extent;
  FrameInputs k{cameraMatrices(s.camera, int(full.width), int(full.height)), s.settings.shading};
  const bool changed = !loop.key || !sameInputs(k, *loop.key);
  if (changed && loop.key) s.lastChange = now;  // the first frame is no motion
  loop.key = k;
  const bool gesture = input.dragging || now - s.lastScroll < 0.3 || uiActive;
  const RenderChoice choice = chooseFrame(s, full, gesture, now);
  buildPyramidWhenStill(s, choice);
  const VkExtent2D t = scaled(full, choice.scale);
  if (t.width != s.renderer.target.width || t.height != s.renderer.target.height)
    resizeTarget(s.renderer, t.width, t.height);
  s.status.targetWidth = t.width;
  s.status.targetHeight = t.height;

  ShadingSettings shading = s.settings.shading;
  shading.method = choice.method;
  shading.samples = choice.samples;
  FrameInputs in{cameraMatrices(s.camera, int(t.width), int(t.height)), shading};
  const bool newChoice = !loop.drawn || !(*loop.drawn == choice);
  const bool restart = changed || newChoice || loop.owedRestart || s.renderer.accumulated == 0 || !s.shown;
  // The prefiltered estimator's levels for this shading (or the split view's right side): asked for, and
  // built in a slice between frames (the GPU is idle here); meanwhile frames draw with neighbouring levels
  // or filtered.
  bool building = false;
  if (choice.method == DE_METHOD_PREFILTERED ||
      (s.renderer.splitAt >= 0.0f && s.renderer.splitMethod == DE_METHOD_PREFILTERED)) {
    ShadingSettings pre = shading;
    pre.method = DE_METHOD_PREFILTERED;
    requestPyramid(s.renderer, pyramidNeedsFor(s.renderer, pre));
    building = !stepPyramid(s.renderer, choice.interactive ? kMovingPyramidSliceMs : kPyramidSliceMs);
  }
  const bool render = restart || building || s.renderer.accumulated < frameLimit(s);
  FrameRecord& rec = loop.rec;
  rec.appMs += (timeNow() - now) * 1000.0 - rec.uiMs;  // the choice, the pyramid slice and a resize
  const bool presented = drawFrame(s, in, restart, render, rec);
  const bool rendered = presented && render;
  loop.owedRestart = restart && !rendered;
  if (rendered) loop.drawn = choice;
  if (rendered && loop.lastRendered) pushHistory(s.status.frameMs, float((now - s.lastFrameTime) * 1000.0));
  if (rendered) s.lastFrameTime = now;
  loop.lastRendered = rendered;
  if (rendered) reportFrameTimes(s, loop, t, now);
  if (presented) {
    const double at = timeNow();
    rec.timeMs = at * 1000.0;
    rec.intervalMs = loop.lastPresent >= 0.0 ? (at - loop.lastPresent) * 1000.0 : 0.0;
    loop.lastPresent = at;
    rec.width = t.width;
    rec.height = t.height;
    rec.method =
        choice.method == DE_METHOD_PREFILTERED && !prefilteredReady(s.renderer) ? DE_METHOD_FILTERED : choice.method;
    rec.samples = choice.samples;
    rec.accumulated = s.renderer.accumulated + (rendered ? 1 : 0);
    rec.interactive = choice.interactive;
    rec.restart = rendered && restart;
    rec.rendered = rendered;
    rec.overlayRedrawn = true;
    loop.pending = rec;
  }
  const bool pendingShot = !s.options->screenshot.empty() && !s.flagShotDone;
  loop.idle = !render && !pendingShot && !s.bench && !busy(s.loaders, true) && !busy(s.loaders, false) &&
              now - s.window.lastEvent > 0.5;
}

// After the fence of the frame presented last: its GPU times complete its record, which the frame
// budget learns from (rendered frames only) and the benchmark writes.
void finishRecord(ViewerSession& s, FrameLoop& loop, const GpuTimes& gpu) {
  if (!loop.pending) return;
  FrameRecord f = *loop.pending;
  loop.pending.reset();
  f.gpu = gpu;
  // The panel's GPU figure: the renderer's part of the last rendered frame (a panel-only frame leaves it).
  if (f.rendered && gpu.render >= 0.0) s.status.gpuMs = float(gpu.render);
  if (f.rendered && gpu.render > 0.0) {
    RenderChoice drawn{float(f.width) / float(std::max(1u, s.presenter.swapchain.extent.width)), f.method, f.samples,
                       f.interactive};
    budgetObserve(s.budget, drawn, double(f.width) * double(f.height) * 1e-6, gpu.render, f.intervalMs);
  }
  if (s.bench) benchRecord(*s.bench, f, f.timeMs * 1e-3);
}

}  // namespace

void runFrameLoop(ViewerSession& s) {
  FrameLoop loop;
  loop.requested = s.presenter.swapchain.extent;
  while (!shouldClose(s.window)) {
    double t = timeNow();
    waitFrame(s.ctx, s.presenter);
    FrameRecord& rec = loop.rec;
    rec = FrameRecord{};
    rec.waitMs = (timeNow() - t) * 1000.0;
    finishRecord(s, loop, gpuTimerRead(s.ctx, s.timer));
    if (s.bench) {
      if (benchBetweenFrames(*s.bench, s, timeNow())) loop.lastPresent = -1.0;  // no interval across the mirror
    }
    updateKernelViews(s, timeNow());  // no frame in flight: the error view may read the target back
    screenshots(s);
    if (shouldClose(s.window)) break;
    releaseHeldKeys(s.window);
    if (s.bench) benchInject(*s.bench, s, timeNow());
    t = timeNow();
    if (loop.idle) {
      glfwWaitEventsTimeout(0.25);
      loop.lastPresent = -1.0;  // a pause is no frame interval
    } else {
      glfwPollEvents();
    }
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
    if (!keepSwapchainCurrent(s, loop, VkExtent2D{uint32_t(fw), uint32_t(fh)})) {
      glfwWaitEventsTimeout(0.1);  // the surface is 0x0 right now: wait for it
      loop.lastPresent = -1.0;
      continue;
    }
    t = timeNow();
    const bool uiActive = drawUi(s);
    rec.uiMs = (timeNow() - t) * 1000.0;
    drawAndPresent(s, loop, input, now, uiActive);
  }
  // The last frame's times (the benchmark's last row).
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
