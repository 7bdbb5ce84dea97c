// viewer.cpp — runViewer: settings and flags, the initial scene, creating and destroying the viewer's parts.
#include "app/viewer/viewer.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <nlohmann/json.hpp>

#include "app/cli/commands.h"
#include "app/cli/figures.h"
#include "app/viewer/cameras.h"
#include "app/viewer/session.h"
#include "renderer/gpu/shader_compiler.h"
#include "renderer/io/data_dirs.h"
#include "renderer/vk/check.h"

namespace diffenv {

namespace fs = std::filesystem;

namespace {

// Files named on the command line must load (InputError, exit 2); remembered ones may have gone:
// then the built-in one, and the reason in the panel.
template <class T, class Load, class Fallback>
T loadInitial(const std::string& name, bool fromFlag, Load load, Fallback fallback, std::string& error) {
  if (fromFlag) return load(name);
  try {
    return load(name);
  } catch (const InputError& e) {
    error = e.message + " (remembered from the settings file)";
    std::fprintf(stderr, "diffenv: warning: %s\n", error.c_str());
    return fallback();
  }
}

std::string shaderDirFor(const ViewerOptions& o) {
  if (o.noHotReload) return {};
  std::error_code ec;
  if (!o.shaderDir.empty()) {
    if (!fs::is_directory(o.shaderDir, ec)) throw InputError{"--shader-dir: " + o.shaderDir + " is not a folder"};
    return o.shaderDir;
  }
  return shaderSourceDir();
}

void setup(ViewerSession& s, const Scene& scene, const Environment& env) {
  const ViewerOptions& o = *s.options;
  ContextOptions co;  // before the window: a bad --device fails without flashing one
  co.deviceIndex = o.device;
  co.validation = validationRequested();
  co.instanceExtensions = requiredInstanceExtensions();
  co.swapchain = true;
  s.ctx = createContext(co);
  s.title = windowTitle(s);
  createWindow(s.window, s.settings.windowWidth, s.settings.windowHeight, s.title);
  VK_CHECK(glfwCreateWindowSurface(s.ctx.instance, s.window.handle, nullptr, &s.surface));
  int fw = 0, fh = 0;
  framebufferSize(s.window, fw, fh);
  VkExtent2D fb{uint32_t(std::max(fw, 1)), uint32_t(std::max(fh, 1))};
  s.presenter =
      createPresenter(s.ctx, s.surface, o.vsync ? PresentPreference::Vsync : PresentPreference::LowLatency, fb);
  s.renderer = createRenderer(s.ctx, s.presenter.swapchain.extent.width, s.presenter.swapchain.extent.height);
  s.renderer.pyramidQuality = pyramidFrom(o.scene);  // --pyramid (its levels are built in the background)
  // The levels of every t, so that the budget can draw any t prefiltered while it moves; the loop asks for
  // the scene's own (built first) while the view is still, and wakes when the worker has finished one.
  s.renderer.pyramidFollowsFrames = false;
  requestEveryRoughness(s.renderer, true);
  setPyramidWake(s.renderer, [] { glfwPostEmptyEvent(); });
  setEnvironment(s.renderer, env);
  setScene(s.renderer, scene);
  s.sceneContent = scene.content;
  s.home = homeCameraFor(s, scene, s.settings.model);
  s.camera = s.home;
  s.imgui = createImgui(s.ctx, s.window.handle, s.presenter);
  s.timer = createGpuTimer(s.ctx);
  s.shaders = {embeddedShaders(), embeddedPresentShaders()};
  s.watch = createShaderWatch(shaderDirFor(o));
  s.status.shaderDir = s.watch.dir;
  if (!o.shaderDir.empty() && !s.watch.dir.empty()) {
    // An explicit shader folder is the source of truth from the start: compile it all now.
    std::vector<std::string> all;
    for (const auto& [name, stamp] : s.watch.stamps) all.push_back(name);
    Recompiled rc = recompileChanged(s.watch.dir, all, s.shaders);
    if (!rc.error.empty()) throw InputError{"--shader-dir: " + firstLines(rc.error, 1)};
    replaceShaders(s.renderer, rc.shaders.scene);
    replacePresentShaders(s.ctx, s.presenter, rc.shaders.present);
    s.shaders = rc.shaders;
  }
  s.status.device = s.ctx.properties.deviceName;
  s.status.presentMode = presentModeName(s.presenter.swapchain.presentMode);
  s.status.settingsPath = s.settingsPath;
  s.text.modelPath = s.settings.model == "sphere" ? "" : s.settings.model;
  s.text.envPath = s.settings.env;
  if (o.verbose)
    std::fprintf(stderr, "diffenv: viewer: %s (%s), %ux%u, %s present, hot reload %s\n", s.ctx.properties.deviceName,
                 s.ctx.driverName.c_str(), s.presenter.swapchain.extent.width, s.presenter.swapchain.extent.height,
                 s.status.presentMode.c_str(), s.watch.dir.empty() ? "off" : s.watch.dir.c_str());
}

void rememberWindowSize(ViewerSession& s) {
  if (!s.window.handle || glfwGetWindowMonitor(s.window.handle) || iconified(s.window)) return;
  int w = 0, h = 0;
  glfwGetWindowSize(s.window.handle, &w, &h);
  if (w >= 64 && h >= 64) {
    s.settings.windowWidth = w;
    s.settings.windowHeight = h;
  }
}

// glfwTerminate on every exit path, after the session (and its window) is gone.
struct GlfwScope {
  GlfwScope() = default;
  GlfwScope(const GlfwScope&) = delete;
  GlfwScope& operator=(const GlfwScope&) = delete;
  ~GlfwScope() { terminateGlfw(); }
};

}  // namespace

// Destroys whatever exists, in reverse order of creation; safe on a partly built session.
ViewerSession::~ViewerSession() {
  waitLoaders(loaders);
  if (ctx.device) vkDeviceWaitIdle(ctx.device);
  destroyGpuTimer(ctx, timer);
  destroyImgui(ctx, imgui);
  destroyPresenter(ctx, presenter);
  destroyRenderer(renderer);
  if (surface) vkDestroySurfaceKHR(ctx.instance, surface, nullptr);
  surface = VK_NULL_HANDLE;
  destroyContext(ctx);
  destroyWindow(window);
}

OrbitCamera homeCameraFor(const ViewerSession& s, const Scene& scene, const std::string& name) {
  const VkExtent2D e = s.presenter.swapchain.extent;  // never 0x0: createSwapchain refuses that
  SceneOptions o = sceneOptionsFor(s.options->scene, name);
  o.values.cameraIndex.reset();  // the settings' index, checked where it was set (app/viewer/cameras.h)
  return withSceneCamera(s, scene, cameraFrom(o, scene, double(e.width) / double(std::max(e.height, 1u))));
}

namespace {

// --frame-target MS|mirror over the saved frame budget (and the flags' --no-frame-budget).
void applyBudgetFlags(ViewerOptions& o, FrameBudget& b) {
  if (!o.frameTargetText.empty()) {
    if (o.frameTargetText == "mirror") {
      if (!o.benchmark) throw InputError{"--frame-target mirror needs --benchmark-interaction"};
      o.frameTargetMirror = true;
    } else {
      char* end = nullptr;
      const double v = std::strtod(o.frameTargetText.c_str(), &end);
      if (end == o.frameTargetText.c_str() || *end || !(v >= kMinTargetMs && v <= kMaxTargetMs))
        throw InputError{"--frame-target: want a time in ms in [" + std::to_string(int(kMinTargetMs)) + ", " +
                         std::to_string(int(kMaxTargetMs)) + "] or `mirror`, got " + o.frameTargetText};
      o.frameTargetMs = float(v);
    }
  }
  if (o.given.count("--no-frame-budget") && (o.frameTargetMs || o.frameTargetMirror))
    throw InputError{"--no-frame-budget and --frame-target cannot be combined"};
  if (o.frameTargetMs) b.targetMs = *o.frameTargetMs;
  if (o.frameTargetMs || o.frameTargetMirror) b.enabled = true;
}

// --camera-index N must name a camera of the model (exit 2); a remembered one that does not is dropped with a
// warning, and --camera starts from the orbit camera whatever the settings file remembers.
void checkCameraIndex(ViewerSession& s, const Scene& scene, const std::set<std::string>& given) {
  std::optional<int>& i = s.settings.cameraIndex;
  if (!i) return;
  if (given.count("--camera-index")) {
    cameraFrom(s.options->scene, scene, 1.0);  // throws InputError when out of range
    return;
  }
  if (given.count("--camera")) {
    i.reset();
    return;
  }
  if (size_t(*i) >= scene.cameras.size()) {
    std::fprintf(stderr, "diffenv: warning: camera index %d (remembered from the settings file): %s has %zu cameras\n",
                 *i, scene.name.c_str(), scene.cameras.size());
    i.reset();
  }
}

}  // namespace

int runViewer(const ViewerOptions& given0, ViewerDriver* driver) {
  ViewerOptions o = given0;
  if (o.benchmarkQuick && !o.benchmark) throw InputError{"--quick needs --benchmark-interaction"};
  std::shared_ptr<InteractionBench> bench = o.benchmark ? createInteractionBench(o) : nullptr;
  // A driven viewer (the demo) and the benchmark neither read nor write the settings file: they start from
  // the defaults and leave no trace.
  std::string path =
      o.noSettings || driver || o.benchmark ? "" : (o.settingsPath.empty() ? defaultSettingsPath() : o.settingsPath);
  ViewerSettings saved;
  if (!path.empty()) {
    std::string warning;
    if (auto loaded = loadSettingsFile(path, &warning)) saved = *loaded;
    if (!warning.empty()) std::fprintf(stderr, "diffenv: warning: %s\n", warning.c_str());
  }
  std::set<std::string> given = o.given;  // and what a named scene (--scene figure5) chose for the flags not given
  given.insert(o.scene.implied.begin(), o.scene.implied.end());
  ViewerSettings settings = applyFlags(saved, o.scene, given);
  if (driver) driver->configure(settings);
  applyBudgetFlags(o, settings.budget);
  if (o.scene.roughnessSource && !o.given.count("--roughness") && !o.given.count("--checker"))
    settings.shading.roughnessMode = *o.scene.roughnessSource;
  if (!o.screenshot.empty()) checkOutputPath(o.screenshot);
  if (o.quitAfterScreenshot && o.screenshot.empty())
    throw InputError{"--quit-after-screenshot needs --screenshot PATH"};
  if (o.printSettings) {
    std::printf("%s\n", settingsToJson(settings).dump(2).c_str());
    return 0;
  }
  shaderDirFor(o);             // a bad --shader-dir is a usage error, before any window opens
  pyramidFrom(o.scene);        // so is a bad --pyramid
  if (driver) driver->open();  // so is a bad timeline

  std::string why = initGlfw();
  if (!why.empty()) {
    const char* display = std::getenv("DISPLAY");
    if (why == "no $DISPLAY")
      std::fprintf(
          stderr, "diffenv: error: no display for the viewer (run `diffenv render -o shot.png` for headless output)\n");
    else
      std::fprintf(
          stderr,
          "diffenv: error: no display for the viewer: %s%s%s (run `diffenv render -o shot.png` for headless output)\n",
          display ? display : "", display ? ": " : "", why.c_str());
    return 1;
  }
  GlfwScope glfw;
  ViewerSession s;
  s.options = &o;
  s.settings = settings;
  s.settingsPath = path;
  s.driver = driver;
  s.bench = bench;
  s.loaders.content = contentFrom(settings.shading);
  s.loaders.wake = [] { glfwPostEmptyEvent(); };  // a resting loop draws the loaded file at once
  Scene scene = loadInitial<Scene>(
      settings.model, given.count("scene") > 0,
      [&](const std::string& name) { return loadSceneOption(name, s.loaders.content); },
      [] { return makeSphereScene(); }, s.status.modelError);
  Environment env = loadInitial<Environment>(
      settings.env, given.count("--env") > 0, loadEnvironmentOption, [] { return makeBuiltinEnvironment(); },
      s.status.envError);
  if (!s.status.modelError.empty()) s.settings.model = "sphere";
  checkCameraIndex(s, scene, given);
  if (!s.status.envError.empty()) s.settings.env = "";
  s.status.modelName = s.settings.model == "sphere" ? "sphere" : fs::path(s.settings.model).filename().string();
  s.status.envName = env.name.empty() ? "builtin" : env.name;
  setup(s, scene, env);
  kernelViewsSetScene(s.views, std::move(scene));  // the split, cone and error views keep them
  kernelViewsSetEnvironment(s.views, std::move(env));
  runFrameLoop(s);
  if (bench) writeBenchResults(*bench, s);
  rememberWindowSize(s);
  persistSettings(s);
  return 0;
}

}  // namespace diffenv
