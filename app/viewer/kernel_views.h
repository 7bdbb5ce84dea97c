// kernel_views.h — the viewer's "kernel and error" views: split view, cone view, error view, their panel
// section and overlays, hooked into the frame loop at three points.
#pragma once
#include <cstdint>
#include <memory>

#include "app/viewer/cone_view.h"
#include "app/viewer/error_view.h"
#include "renderer/core/scene.h"
#include "renderer/cpu/bvh.h"
#include "renderer/io/environment.h"

namespace diffenv {

struct ViewerSession;

struct KernelViews {
  // CPU copies of what the renderer shows: the reference and the picking need them.
  std::shared_ptr<const Scene> scene;
  std::shared_ptr<const Environment> env;
  uint64_t sceneGen = 0, envGen = 0;
  std::unique_ptr<Bvh> bvh;  // of `scene`, built on the first pick
  uint64_t bvhGen = 0;
  ConeView cone;
  ErrorView error;
};

// After the renderer took a new scene / environment: keeps it (moved in, so no second copy).
void kernelViewsSetScene(KernelViews& k, Scene scene);
void kernelViewsSetEnvironment(KernelViews& k, Environment env);

// After waitFrame (no frame in flight): starts, cancels and collects the reference; reads the target back
// when the error view needs it (at most once a second while accumulating). Nothing when both views are off.
void updateKernelViews(ViewerSession& s, double now);

// Between ImGui::NewFrame and ImGui::Render, after the panel: this section of the panel (appended to
// the "diffenv" window when it is shown), the heat map, the inset and the click that picks a pixel.
void drawKernelViews(ViewerSession& s);

}  // namespace diffenv
