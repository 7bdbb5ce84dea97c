// renderer.h — draws the scene into its own HDR target, accumulating a running mean over frames.
//
// Headless capture reads the target back; a presenter (app/) samples it and blits to a swapchain.
#pragma once
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/settings.h"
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
  PyramidConfig pyramidConfig;
  GpuPyramid pyramid;             // built on first use of DE_METHOD_PREFILTERED, dropped with its environment
  double pyramidBudgetMs = -1.0;  // per updateFrameParams; < 0: build it whole before the first frame
  GpuScene scene;
  RenderTarget target;
  VkQueryPool timestamps = VK_NULL_HANDLE;
  uint32_t timestampCapacity = 0;  // frames per batch that the pool holds
  uint32_t accumulated = 0;        // frames in the running mean
  uint32_t method = 0;             // DE_METHOD_* of the frames recorded now (picks the shade pipeline)
  bool normalMaps = true;          // ... normal maps on, tint on: the pipeline variants (pipelines.h)
  bool tint = false;
  // Split view: columns from splitAt x width on are shaded by splitMethod (same camera, same pixel seeds and
  // frame indices); splitAt < 0: off. The caller restarts accumulation when it changes these.
  float splitAt = -1.0f;
  uint32_t splitMethod = 0;
  uint32_t splitShading = 0;  // splitMethod as recorded now (prefiltered: filtered until the pyramid is built)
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

// Builds (or continues building, for about budgetMs; < 0: to the end) the roughness pyramid of the
// current environment. Returns true once it is complete. updateFrameParams calls it with
// r.pyramidBudgetMs when the method is prefiltered; until it is complete those frames use the
// filtered estimator, and completion restarts accumulation.
bool ensurePyramid(Renderer& r, double budgetMs = -1.0);
// Every pyramid level the current shading needs is built: the prefiltered estimator draws itself
// (not its filtered stand-in) from the next frame on.
bool prefilteredReady(const Renderer& r);

// Writes FrameParams for `in` (call before recording, with no frame in flight).
void updateFrameParams(Renderer& r, const FrameInputs& in);

// Records one frame into the running mean: frame index r.accumulated, blend weight 1/(k+1); restart
// (or accumulated == 0) starts a new mean. The target ends in COLOR_ATTACHMENT_OPTIMAL.
void recordFrame(Renderer& r, VkCommandBuffer cmd, bool restart);

// Renders `frames` frames headless (restarting the mean) and returns each frame's GPU time in ms
// (from timestamp queries; measured on the CPU per submitted batch when the queue has none).
std::vector<double> renderFrames(Renderer& r, const FrameInputs& in, uint32_t frames);

// Copies the target to the host: linear RGBA float.
ImageRGBA readbackTarget(Renderer& r);

}  // namespace diffenv
