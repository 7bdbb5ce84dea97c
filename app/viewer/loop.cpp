// loop.cpp — one iteration per frame: events, loads, hot reload, panel, accumulate, present.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/viewer/gestures.h"
#include "app/viewer/screenshot.h"
#include "app/viewer/session.h"
#include "app/viewer/ui.h"
#include "renderer/gpu/shader_compiler.h"
#include "renderer/vk/check.h"

namespace diffenv {

namespace fs = std::filesystem;

namespace {

constexpr double kPyramidSliceMs = 30.0;  // the prefiltered pyramid's build per frame loop iteration

bool sameShading(const ShadingSettings& a, const ShadingSettings& b) {
  return a.roughnessMode == b.roughnessMode && a.uniformRoughness == b.uniformRoughness && a.checkerA == b.checkerA &&
         a.checkerB == b.checkerB && a.checkerScale == b.checkerScale && a.method == b.method &&
         a.samples == b.samples && a.seed == b.seed && a.background == b.background &&
         a.luminanceClamp == b.luminanceClamp;
}

bool sameInputs(const FrameInputs& a, const FrameInputs& b) {
  return a.camera.viewProj == b.camera.viewProj && a.camera.eye == b.camera.eye && sameShading(a.shading, b.shading);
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

void takeScreenshot(ViewerSession& s, const std::string& path, const std::string& ext) {
  Result<std::string> r = writeScreenshot(s.renderer, path, ext, s.settings.display);
  s.status.screenshotFailed = !r;
  s.status.screenshotMessage = r ? "saved " + *r : r.error();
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
  if (s.renderer.accumulated < need) return;
  // Prefiltered draws with neighbouring levels or the filtered estimator until its levels are built: wait.
  if (s.settings.shading.method == DE_METHOD_PREFILTERED && !prefilteredReady(s.renderer)) return;
  takeScreenshot(s, o.screenshot, "");
  s.flagShotDone = true;
  if (o.quitAfterScreenshot) requestClose(s.window);
}

void handleInput(ViewerSession& s, const WindowInput& in, int fw, int fh, double now) {
  orbit(s.camera, in.orbitDx, in.orbitDy);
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

void finishLoads(ViewerSession& s) {
  if (auto m = takeModel(s.loaders)) {
    std::string error = m->error;
    if (m->value) {
      try {
        setScene(s.renderer, *m->value);
        s.home = homeCameraFor(s, *m->value, m->name);
        s.camera = s.home;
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

// Records and presents one frame; returns whether the renderer drew (false: only the panel changed).
bool drawFrame(ViewerSession& s, const FrameInputs& in, bool restart, bool render) {
  uint32_t image = 0;
  if (!acquireImage(s.ctx, s.presenter, image)) return false;
  VkCommandBuffer cmd = beginFrameCommands(s.ctx, s.presenter);
  if (render) {
    updateFrameParams(s.renderer, in);
    gpuTimerBegin(s.timer, cmd);
    recordFrame(s.renderer, cmd, restart);
    gpuTimerEnd(s.timer, cmd);
    s.shown = in;
  }
  recordPresentPass(s.ctx, s.presenter, s.renderer.target.color, image, s.settings.display, imguiRecord);
  submitAndPresent(s.ctx, s.presenter, image);
  return render;
}

}  // namespace

void runFrameLoop(ViewerSession& s) {
  VkExtent2D requested = s.presenter.swapchain.extent;  // the framebuffer size the swapchain was made for
  std::optional<FrameInputs> key;                       // camera + shading at full size: what "changed" means
  bool idle = false, lastRendered = false;
  bool owedRestart = false;  // a change whose frame was not drawn (out-of-date swapchain)
  double nextReport = 5.0;   // --verbose: frame statistics every 5 s
  while (!shouldClose(s.window)) {
    waitFrame(s.ctx, s.presenter);
    double gpu = gpuTimerRead(s.ctx, s.timer);
    if (gpu >= 0.0) s.status.gpuMs = float(gpu);
    screenshots(s);
    if (shouldClose(s.window)) break;
    releaseHeldKeys(s.window);
    if (idle) glfwWaitEventsTimeout(0.25);
    else glfwPollEvents();
    const double now = timeNow();

    int fw = 0, fh = 0;
    framebufferSize(s.window, fw, fh);
    if (fw <= 0 || fh <= 0 || iconified(s.window)) {  // minimised: no swapchain of zero size, just wait
      takeInput(s.window);
      glfwWaitEventsTimeout(0.5);
      continue;
    }
    WindowInput input = takeInput(s.window);
    handleInput(s, input, fw, fh, now);
    if (s.demo) updateDemo(s, input, now);  // --demo: pauses on input, else sets camera, shading, environment
    finishLoads(s);
    hotReload(s, now);

    VkExtent2D fb{uint32_t(fw), uint32_t(fh)};
    if (s.presenter.stale || fb.width != requested.width || fb.height != requested.height) {
      if (!recreateSwapchain(s.ctx, s.presenter, fb)) {  // the surface is 0x0 right now: wait for it
        glfwWaitEventsTimeout(0.1);
        continue;
      }
      requested = fb;
      imguiSwapchainChanged(s.imgui, s.presenter);
      if (s.options->verbose)
        std::fprintf(stderr, "diffenv: viewer: swapchain %ux%u\n", s.presenter.swapchain.extent.width,
                     s.presenter.swapchain.extent.height);
    }
    const VkExtent2D full = s.presenter.swapchain.extent;

    // The panel, drawn from last frame's numbers; its edits count for this frame.
    s.status.accumulated = s.renderer.accumulated;
    s.status.frameLimit = frameLimit(s);
    imguiNewFrame();
    UiRequests req;
    if (s.settings.showPanel) req = drawPanel(s.settings, s.status, s.text);
    for (int i = 0; i < 2; ++i) s.window.panelMin[i] = req.panelMin[i], s.window.panelMax[i] = req.panelMax[i];
    drawViewerOverlays(s);  // demo captions, figure labels
    const bool uiActive = ImGui::IsAnyItemActive();
    ImGui::Render();
    applyRequests(s, req);

    // Restart on any change of camera or shading; preview scale while a gesture keeps changing them.
    FrameInputs k{cameraMatrices(s.camera, int(full.width), int(full.height)), s.settings.shading};
    bool changed = !key || !sameInputs(k, *key);
    key = k;
    if (changed) s.lastChange = now;
    bool gesture = input.dragging || now - s.lastScroll < 0.3 || uiActive;
    bool preview = gesture && now - s.lastChange < 0.3 && s.settings.previewScale < 0.999f;
    uint32_t tw = preview ? std::max(1u, uint32_t(full.width * s.settings.previewScale + 0.5f)) : full.width;
    uint32_t th = preview ? std::max(1u, uint32_t(full.height * s.settings.previewScale + 0.5f)) : full.height;
    if (tw != s.renderer.target.width || th != s.renderer.target.height) resizeTarget(s.renderer, tw, th);
    s.status.preview = preview;
    s.status.targetWidth = tw;
    s.status.targetHeight = th;

    FrameInputs in{cameraMatrices(s.camera, int(tw), int(th)), s.settings.shading};
    // The prefiltered estimator's levels for this shading: asked for, and built in a slice of about 30 ms
    // between frames (the GPU is idle here); meanwhile frames draw with neighbouring levels or filtered.
    bool building = false;
    if (s.settings.shading.method == DE_METHOD_PREFILTERED) {
      requestPyramid(s.renderer, pyramidNeedsFor(s.renderer, s.settings.shading));
      building = !stepPyramid(s.renderer, kPyramidSliceMs);
    }
    bool restart = changed || owedRestart || s.renderer.accumulated == 0 || !s.shown;
    bool render = restart || building || s.renderer.accumulated < frameLimit(s);
    bool rendered = drawFrame(s, in, restart, render);
    owedRestart = restart && !rendered;
    if (rendered && lastRendered) pushHistory(s.status.frameMs, float((now - s.lastFrameTime) * 1000.0));
    if (rendered) s.lastFrameTime = now;
    lastRendered = rendered;
    if (s.options->verbose && rendered && now >= nextReport && !s.status.frameMs.empty()) {
      nextReport = now + 5.0;
      std::vector<float> v = s.status.frameMs;
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      std::fprintf(stderr,
                   "diffenv: viewer: %ux%u%s frame %.1f ms (median of %zu), GPU %.1f ms, %u frames accumulated\n", tw,
                   th, preview ? " (preview)" : "", v[v.size() / 2], v.size(), s.status.gpuMs, s.renderer.accumulated);
    }
    bool pendingShot = !s.options->screenshot.empty() && !s.flagShotDone;
    idle =
        !render && !pendingShot && !busy(s.loaders, true) && !busy(s.loaders, false) && now - s.window.lastEvent > 0.5;
  }
}

std::string windowTitle(const ViewerSession& s) { return "diffenv - " + s.status.modelName + " - " + s.status.envName; }

void persistSettings(ViewerSession& s) {
  if (s.settingsPath.empty()) return;
  std::string err = saveSettingsFile(s.settingsPath, s.settings);
  if (!err.empty()) std::fprintf(stderr, "diffenv: warning: %s\n", err.c_str());
}

}  // namespace diffenv
