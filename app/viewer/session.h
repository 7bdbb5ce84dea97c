// session.h — the parts of a running viewer, created by runViewer and driven by the frame loop.
#pragma once
#include <memory>
#include <optional>
#include <string>

#include "app/cli/settings.h"
#include "app/viewer/budget.h"
#include "app/viewer/driver.h"
#include "app/viewer/imgui_backend.h"
#include "app/viewer/interaction_bench.h"
#include "app/viewer/kernel_views.h"
#include "app/viewer/loader.h"
#include "app/viewer/presenter.h"
#include "app/viewer/reload.h"
#include "app/viewer/state.h"
#include "app/viewer/still_view.h"
#include "app/viewer/timing.h"
#include "app/viewer/viewer.h"
#include "app/viewer/watch.h"
#include "app/viewer/window.h"
#include "renderer/gpu/renderer.h"

namespace diffenv {

// Owns its parts: the destructor destroys whatever was created, in reverse order, on every exit path.
struct ViewerSession {
  ViewerSession() = default;
  ViewerSession(const ViewerSession&) = delete;
  ViewerSession& operator=(const ViewerSession&) = delete;
  ~ViewerSession();

  const ViewerOptions* options = nullptr;
  ViewerSettings settings;
  std::string settingsPath;  // "" = not persisted
  Window window;
  VulkanContext ctx;
  VkSurfaceKHR surface = VK_NULL_HANDLE;
  Renderer renderer;
  Presenter presenter;
  ImguiLayer imgui;
  GpuTimer timer;
  ShaderWatch watch;
  ShaderCache shaders;
  Loaders loaders;
  ViewerStatus status;
  UiText text;
  OrbitCamera camera, home;          // home: where R returns to
  std::optional<FrameInputs> shown;  // what the running mean holds
  double lastChange = -1e9;          // glfwGetTime() of the last change of FrameInputs
  double lastScroll = -1e9;
  double lastFrameTime = 0.0;
  bool wantPng = false, wantExr = false;  // P / Shift+P: after the current frame
  bool flagShotDone = false;
  std::string title;                        // the window's title now
  ViewerDriver* driver = nullptr;           // --demo: drives camera, shading and environment (app/viewer/driver.h)
  BudgetController budget;                  // the frame budget's measurements (app/viewer/budget.h)
  std::shared_ptr<InteractionBench> bench;  // --benchmark-interaction: the script and its records
  KernelViews views;                        // split, cone and error views (app/viewer/kernel_views.h)
  StillView still;                          // the still view's convergence (app/viewer/still_view.h)
  double redrawUntil = 0.0;                 // draw the panel until then even if nothing else moves
  FileFollow files;                         // the model's and the environment's files, reloaded on change (watch.h)

  SceneContent sceneContent;                 // what the model shown was loaded with (normal maps, base colour)
  std::optional<SceneContent> contentAsked;  // the last reload for more content (not repeated if it failed)
};

// Runs until the window closes (Esc, close button, --quit-after-screenshot).
void runFrameLoop(ViewerSession& s);
// The driver's frame (app/viewer/driver.cpp): once per frame, after the user's input is applied.
void driveViewer(ViewerSession& s, const WindowInput& in, double now);
// Between ImGui::NewFrame and ImGui::Render: the figure labels of a named scene (figure6's "t = 0.0" ...) and
// the driver's text, in the caption font.
void drawViewerOverlays(ViewerSession& s);
// The settings file write: on exit and after a file change.
void persistSettings(ViewerSession& s);
std::string windowTitle(const ViewerSession& s);
// Where R returns to for `scene` shown under `name`: cameraFrom, with a named scene's lens and, where it
// frames itself, the distance that fits the window's shape.
OrbitCamera homeCameraFor(const ViewerSession& s, const Scene& scene, const std::string& name);

}  // namespace diffenv
