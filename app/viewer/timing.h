// timing.h — GPU time of the renderer's part of a frame (timestamp queries) and a frame-time history.
#pragma once
#include <cstddef>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"

namespace diffenv {

struct GpuTimer {
  VkQueryPool pool = VK_NULL_HANDLE;  // null: the queue has no timestamps
  double periodMs = 0.0;
  bool written = false;  // the last submitted frame wrote both queries
};

GpuTimer createGpuTimer(const VulkanContext& ctx);
void destroyGpuTimer(const VulkanContext& ctx, GpuTimer& t);
void gpuTimerBegin(GpuTimer& t, VkCommandBuffer cmd);  // resets and writes the first stamp
void gpuTimerEnd(GpuTimer& t, VkCommandBuffer cmd);
// After the frame's fence: its time in ms, or a negative number if it was not timed.
double gpuTimerRead(const VulkanContext& ctx, GpuTimer& t);

// Keeps the last `capacity` values, oldest first.
void pushHistory(std::vector<float>& h, float v, size_t capacity = 120);

}  // namespace diffenv
