// timing.h — GPU time of each part of a window frame (timestamp queries) and a frame-time history.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"

namespace diffenv {

// The stamps a frame writes, in order: before the renderer, after it, after the tone-map draw, after
// the overlay (the panel and captions). A part that was not recorded this frame repeats the stamp
// before it, so its time reads 0.
enum GpuStamp : uint32_t { kStampBegin, kStampRender, kStampTonemap, kStampOverlay, kStampCount };

struct GpuTimer {
  VkQueryPool pool = VK_NULL_HANDLE;  // null: the queue has no timestamps
  double periodMs = 0.0;
  bool written = false;  // the last submitted frame wrote every stamp
};

// One frame's GPU times in ms; negative: not timed.
struct GpuTimes {
  double render = -1.0, tonemap = -1.0, overlay = -1.0;
  double total() const { return render < 0.0 ? -1.0 : render + tonemap + overlay; }
};

GpuTimer createGpuTimer(const VulkanContext& ctx);
void destroyGpuTimer(const VulkanContext& ctx, GpuTimer& t);
// Resets the pool and writes kStampBegin: the first command of the frame.
void gpuTimerBegin(GpuTimer& t, VkCommandBuffer cmd);
void gpuTimerStamp(GpuTimer& t, VkCommandBuffer cmd, GpuStamp stamp);
// After the frame's fence: its times, or all negative if it was not timed.
GpuTimes gpuTimerRead(const VulkanContext& ctx, GpuTimer& t);

// One presented window frame, step by step: what -v reports, what the frame budget learns from and
// what `--benchmark-interaction` writes (one CSV row each). Times in ms.
struct FrameRecord {
  double timeMs = 0.0;      // when it was presented (the benchmark: since its script started)
  double intervalMs = 0.0;  // since the previous present; 0 for the first
  // The main thread, in the order of an iteration:
  double waitMs = 0.0;     // the previous frame's fence and the swapchain acquire
  double eventsMs = 0.0;   // glfwPollEvents and the input callbacks
  double appMs = 0.0;      // input handling, loads, hot reload, swapchain checks, pyramid slices
  double uiMs = 0.0;       // building the panel (ImGui on the CPU)
  double recordMs = 0.0;   // target resize, parameters, command recording and submit
  double presentMs = 0.0;  // vkQueuePresentKHR (lavapipe: waits for the frame, then the window system copy)
  double cpuMs() const { return eventsMs + appMs + uiMs + recordMs; }
  GpuTimes gpu;                     // read after the frame's fence
  uint32_t width = 0, height = 0;   // render size
  uint32_t firstRow = 0, rows = 0;  // the rows the renderer drew in this submission (a still frame's band)
  uint32_t windowWidth = 0;         // the swapchain's width (scale = width / windowWidth)
  uint32_t method = 0, samples = 0, accumulated = 0;
  bool interactive = false;     // the frame budget chose it for a moving view
  bool restart = false;         // the running mean restarted with it
  bool rendered = false;        // false: only the panel changed
  bool overlayRedrawn = false;  // the panel was drawn again (not the cached one)
  bool presented = false;       // false: a band of a still frame, submitted without an image
};

// Keeps the last `capacity` values, oldest first.
void pushHistory(std::vector<float>& h, float v, size_t capacity = 120);

}  // namespace diffenv
