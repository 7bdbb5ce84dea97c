// renderer.h — draws the scene into its own HDR target, accumulating a running mean over frames.
//
// Headless capture reads the target back; a presenter (app/) samples it and blits to a swapchain.
#pragma once
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
#include "renderer/cpu/pyramid_reads.h"
#include "renderer/gpu/environment.h"
#include "renderer/gpu/pipelines.h"
#include "renderer/gpu/pyramid.h"
#include "renderer/gpu/scene.h"
#include "renderer/io/environment.h"
#include "renderer/io/image_io.h"
#include "renderer/vk/context.h"

namespace diffenv {

struct RenderTarget {
  Image color;  // kColorFormat; the running mean of the frames since the last restart
  Image depth;
  VkFramebuffer framebuffer = VK_NULL_HANDLE;
  uint32_t width = 0, height = 0;
  bool written = false;  // a frame has been drawn into color (so a restart needs no clear)
};

struct Renderer {
  const VulkanContext* ctx = nullptr;
  Layouts layouts;
  Pipelines pipelines;
  Buffer frameUbo;  // gpu::FrameParams, host visible
  VkDescriptorPool framePool = VK_NULL_HANDLE;
  VkDescriptorSet frameSet = VK_NULL_HANDLE;
  Image white;      // 1x1 R8 = 1: materials without a roughness texture
  Image noPyramid;  // 1x1 black until a pyramid is built
  VkSampler whiteSampler = VK_NULL_HANDLE;
  VkSampler pyramidSampler = VK_NULL_HANDLE;
  Buffer pyramidUbo;  // gpu::PyramidParams, host visible
  GpuEnvironment env;
  std::shared_ptr<const Environment> hostEnv;  // the environment's host copy: the pyramid's CPU builds read it
  PyramidQuality pyramidQuality;               // setPyramidQuality
  GpuPyramid pyramid;                          // levels asked for by prefiltered frames, dropped with the environment
  uint64_t pyramidTable = 0;                   // pyramid.tableVersion last written to pyramidUbo
  bool pyramidExact = false;                   // the frames use every level they need (not neighbours)
  // The prefiltered first frame's weight in the running mean, in frames of the corrected estimator that
  // follows it: what the build estimated it is worth (docs/performance.md: the mean stays at least as
  // good as the first frame and converges to the exact expectation). Set by updateFrameParams.
  double pyramidFrameWeight = 1.0;
  // What the frames of the running mean read of the pyramid (set by updateFrameParams) and the levels the
  // shader's table held when they were drawn: a new table restarts the mean only when it changes what they
  // read (pyramidChangeRestartsMean).
  PyramidReaders pyramidShown;
  std::vector<double> pyramidLevels;
  // updateFrameParams asks for the levels a prefiltered frame shows (headless rendering). A frame loop that
  // asks for them itself (the viewer: only while the view is still, so that a slider's every t is not
  // asked for in turn) sets this false.
  bool pyramidFollowsFrames = true;
  bool pyramidEveryT = false;         // requestEveryRoughness
  std::function<void()> pyramidWake;  // setPyramidWake
  RoughnessSummary roughness;         // of the scene: which levels a shading needs
  GpuScene scene;
  RenderTarget target;
  VkQueryPool timestamps = VK_NULL_HANDLE;
  uint32_t timestampCapacity = 0;  // frames per batch that the pool holds
  uint32_t accumulated = 0;        // frames in the running mean
  uint32_t method = 0;             // DE_METHOD_* of the frames recorded now (picks the shade pipeline)
  uint32_t askedMethod = 0;        // ... what they asked for (prefiltered draws filtered until it can)
  uint32_t samples = 1;            // samples per pixel of those frames
  bool normalMaps = true;          // ... normal maps on, tint on: the pipeline variants (pipelines.h)
  bool tint = false;
  bool blurredBackground = false;  // the background through the kernel at its roughness (background.frag)
  uint32_t view = DE_VIEW_SHADED;  // a debug view (--view): its pipelines, no estimator, no background
  // Split view: columns from splitAt x width on are shaded by splitMethod (same camera, same pixel seeds and
  // frame indices); splitAt < 0: off. The caller restarts accumulation when it changes these.
  float splitAt = -1.0f;
  uint32_t splitMethod = 0;
  uint32_t splitShading = 0;  // splitMethod as recorded now (prefiltered: filtered until its levels are usable)
  bool splitExact = false;    // ... prefiltered with every level it needs (as pyramidExact for the left side)
};

Renderer createRenderer(const VulkanContext& ctx, uint32_t width, uint32_t height);
void destroyRenderer(Renderer& r);

// Replacing the scene or environment restarts accumulation. Throws InputError if the device cannot hold it.
void setEnvironment(Renderer& r, const Environment& env);
void setScene(Renderer& r, const Scene& scene);
void resizeTarget(Renderer& r, uint32_t width, uint32_t height);
// Swaps in pipelines built from other SPIR-V (shader hot reload); throws VulkanError and keeps the old ones.
void replaceShaders(Renderer& r, const ShaderSet& shaders);

// What one frame shows. Changing any of it is the caller's cue to restart accumulation.
struct FrameInputs {
  CameraMatrices camera;
  ShadingSettings shading;
};

// ---- the prefiltered estimator's pyramid ------------------------------------------------------------------
//
// Levels exist for the roughness values a shading shows (renderer/cpu/pyramid.h: pyramidNeeds): one per
// uniform t, two for a checker, a few spaced by their error for a roughness texture; t = 0 needs none.
// updateFrameParams asks for the levels of prefiltered frames itself; a frame loop calls stepPyramid
// between frames (it builds, never draws). Until every level is built, prefiltered frames draw with the
// neighbouring levels if they bracket every t shown, else with the filtered estimator.
// A new table of levels restarts the running mean only when the estimator on screen reads a level that came,
// went or now brackets its t differently (pyramidChangeRestartsMean): never for paper, stratified, filtered
// or a debug view; for prefiltered drawn with neighbouring levels or a texture's range when a level lands in
// what it interpolates; never for the same levels moved in the atlas.

// Replaces the pyramid's quality knobs (drops the levels built so far).
void setPyramidQuality(Renderer& r, const PyramidQuality& quality);
// The levels `shading` needs with the current scene.
PyramidNeeds pyramidNeedsFor(const Renderer& r, const ShadingSettings& shading);
// Asks for those levels (cheap when nothing changed).
void requestPyramid(Renderer& r, const PyramidNeeds& needs);
// Asks for the levels `shading` shows with the prefiltered estimator, whichever estimator it names.
void requestPrefiltered(Renderer& r, const ShadingSettings& shading);
// Asks for (or drops) the levels of every t in [0, 1] besides: built in the background (a worker thread at
// low priority on a CPU device) after the levels asked for, nearest their t first, so that prefiltered
// frames can draw any t the slider, the checker or a texture shows (prefilteredCovers). Survives a new
// environment.
void requestEveryRoughness(Renderer& r, bool wanted);
// Called from the worker thread whenever a background task ends (the viewer wakes its event wait).
void setPyramidWake(Renderer& r, std::function<void()> wake);
// Asks for exactly these roughness values (t > 0; 0 is the environment itself).
void requestPyramidLevels(Renderer& r, const std::vector<double>& ts);
// budgetMs < 0: builds everything asked for now (not the background's every t). budgetMs >= 0: never waits
// for a build: uploads what the worker finished and hands it the next task (CPU builder), or runs the GPU
// builder for about budgetMs. Returns true when every level asked for is built.
bool stepPyramid(Renderer& r, double budgetMs);
// Work is running or due: a frame loop keeps calling stepPyramid (and may rest when it is false).
bool pyramidBusy(const Renderer& r);
// Every level asked for last is built: a prefiltered frame of that shading now is exact.
bool prefilteredReady(const Renderer& r);
// ... and `shading` is what was asked for (with pyramidFollowsFrames off a frame may show another t).
bool prefilteredExact(const Renderer& r, const ShadingSettings& shading);
// Prefiltered frames can draw `shading`'s t within the pyramid's tolerance now (exact levels, or levels of
// every t around them): what a moving view may use.
bool prefilteredCovers(const Renderer& r, const ShadingSettings& shading);
// The build's error estimates for the current prefiltered shading's levels (gpuPyramidErrorEstimate): the
// first frame's display RMS error and a corrected sample's variance. False when not known.
bool prefilteredErrorEstimate(const Renderer& r, double& rms, double& variance);
// "pyramid: N levels, WxH atlas, X MB, built in Y ms" and the levels (t, nodes, texels, ms, builder).
std::string pyramidReport(const Renderer& r);
// Milliseconds spent building the levels asked for now.
double pyramidBuildMs(const Renderer& r);

// Writes FrameParams for `in` (call before recording, with no frame in flight).
void updateFrameParams(Renderer& r, const FrameInputs& in);

// Records one frame into the running mean: frame index r.accumulated, blend weight 1/(k+1); restart
// (or accumulated == 0) starts a new mean. Prefiltered: frame 0 is the pyramid's lookup, the frames after
// it the corrected estimator, weighted 1/(k + pyramidFrameWeight). The target ends in COLOR_ATTACHMENT_OPTIMAL.
// Rows [rowBegin, rowEnd) only: a heavy frame drawn in bands over several submissions, so that none holds
// the GPU long (the viewer's still frames); each band is exactly that part of the whole frame, and the
// frame counts (r.accumulated) once its last band is recorded. restart: with the first band only.
void recordFrame(Renderer& r, VkCommandBuffer cmd, bool restart, uint32_t rowBegin = 0, uint32_t rowEnd = UINT32_MAX);

// Renders `frames` frames headless (restarting the mean) and returns each frame's GPU time in ms
// (from timestamp queries; measured on the CPU per submitted batch when the queue has none).
std::vector<double> renderFrames(Renderer& r, const FrameInputs& in, uint32_t frames);

// Copies the target to the host: linear RGBA float.
ImageRGBA readbackTarget(Renderer& r);

}  // namespace diffenv
