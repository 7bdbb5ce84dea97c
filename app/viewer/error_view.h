// error_view.h — the error view: the exact expectation of the still view, computed in the background at a
// reduced size by the CPU reference (renderer/cpu/reference.h), against the running mean on screen.
//
// Reference pixel (x, y) is target pixel (x k + k/2, y k + k/2): gridCamera moves the pixel centres of the
// small image onto those of the target, so no resampling stands between the two.
#pragma once
#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "renderer/core/camera.h"
#include "renderer/core/parallel.h"
#include "renderer/core/result.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
#include "renderer/cpu/raster.h"
#include "renderer/io/environment.h"
#include "renderer/io/image_io.h"

namespace diffenv {

struct ErrorGrid {
  int k = 1;       // target pixels per reference pixel, per side
  int offset = 0;  // k / 2: the target pixel a reference pixel stands for within its k x k block
  int width = 0, height = 0;
};
ErrorGrid errorGrid(int targetWidth, int targetHeight, int k);

// The camera whose width x height pixel centres (grid.width x grid.height) are the grid's target pixels
// (rays only: the reference's coverage needs the full frame's camera, ReferenceJob).
CameraMatrices gridCamera(const CameraMatrices& full, int targetWidth, int targetHeight, const ErrorGrid& g);

// The first grid column whose target pixel is at or right of target column x (the split view's divider).
int firstGridColumnAt(const ErrorGrid& g, uint32_t x);

// The target's pixels at the grid, as a grid.width x grid.height image.
ImageRGBA sampleGrid(const ImageRGBA& target, const ErrorGrid& g);

// Threads for the reference: the cores the renderer leaves. lavapipe (cpuDevice) rasterises on
// LP_NUM_THREADS threads (unset: one per core); a GPU leaves all but the main thread's core. At least 1.
int referenceThreads(unsigned hardwareThreads, bool cpuDevice, const char* lpNumThreads);

struct ErrorFigures {
  std::vector<float> map;  // per-pixel display error (displayErrorMap), grid size
  double psnr = 0.0;       // dB, display images (inf when equal)
  double rmse = 0.0;       // linear
  double maxError = 0.0;   // largest value of map
};
// The estimate against the reference with the viewer's display settings (compareImages, displayErrorMap).
Result<ErrorFigures> errorFigures(const ImageRGBA& estimate, const ImageRGBA& reference,
                                  const DisplaySettings& display);

// PSNR (dB) of the map's columns [x0, x1) (a side of the split view): 10 log10(1 / mean(map^2)), as
// compareImages computes it over the whole image; inf when they are all 0, nan when there are none.
double psnrOfColumns(const std::vector<float>& map, int width, int height, int x0, int x1);

// One background renderReference: its own thread at idle priority (SCHED_IDLE, else nice 19) with
// `threads` workers (parallelFor's), which inherit it. cancel() makes it give up after the pixels it is on;
// the destructor cancels and joins.
class ReferenceJob {
 public:
  // The grid `g` of a targetWidth x targetHeight frame seen through that frame's camera: the reference's
  // rasteriser works on the frame's own pixels (raster.h), so the grid covers what the frame covers there;
  // subPixelBits: the device's VkPhysicalDeviceLimits::subPixelPrecisionBits.
  ReferenceJob(std::shared_ptr<const Scene> scene, std::shared_ptr<const Environment> env, const CameraMatrices& camera,
               const ShadingSettings& shading, int targetWidth, int targetHeight, const ErrorGrid& g, int threads,
               std::function<void()> onDone, int subPixelBits = kLavapipeSubPixelBits);
  // A whole width x height frame.
  ReferenceJob(std::shared_ptr<const Scene> scene, std::shared_ptr<const Environment> env, const CameraMatrices& camera,
               const ShadingSettings& shading, int width, int height, int threads, std::function<void()> onDone)
      : ReferenceJob(std::move(scene), std::move(env), camera, shading, width, height, ErrorGrid{1, 0, width, height},
                     threads, std::move(onDone)) {}
  ~ReferenceJob();
  ReferenceJob(const ReferenceJob&) = delete;
  ReferenceJob& operator=(const ReferenceJob&) = delete;

  void cancel() { cancelled_ = true; }
  bool done() const { return done_; }
  double progress() const { return progress_; }
  double seconds() const { return seconds_; }
  // After done(): the image (empty when cancelled or failed) and the error ("" unless it failed).
  ImageRGBA& image() { return image_; }
  const std::string& error() const { return error_; }

 private:
  std::atomic<bool> cancelled_{false}, done_{false};
  std::atomic<double> progress_{0.0};
  double seconds_ = 0.0;
  ImageRGBA image_;
  std::string error_;
  BackgroundThread thread_;  // last: joined before the members it writes go
};

// What the viewer keeps for the error view.
struct ErrorKey {
  glm::mat4 viewProj{0.0f};
  glm::vec3 eye{0.0f};
  ShadingSettings shading;
  uint32_t width = 0, height = 0;
  int k = 0;
  uint64_t sceneGen = 0, envGen = 0;
  bool operator==(const ErrorKey& o) const {
    return viewProj == o.viewProj && eye == o.eye && shading == o.shading && width == o.width && height == o.height &&
           k == o.k && sceneGen == o.sceneGen && envGen == o.envGen;
  }
};

struct ErrorView {
  std::unique_ptr<ReferenceJob> job;                   // running for `key`
  std::vector<std::unique_ptr<ReferenceJob>> retired;  // cancelled, winding down
  std::optional<ErrorKey> key;                         // what job / reference are for
  ErrorGrid grid;
  std::optional<ImageRGBA> reference;
  double referenceSeconds = 0.0;
  int threads = 0;
  ImageRGBA estimate;  // the target at the grid
  uint32_t estimateFrames = 0;
  double lastReadback = -1e9;
  std::optional<ErrorFigures> figures;
  DisplaySettings figuresDisplay;
  std::string message;  // the last failure, one line
};

// Cancels the running job and forgets the reference (the view changed).
void resetErrorView(ErrorView& e);

}  // namespace diffenv
