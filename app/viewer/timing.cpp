// timing.cpp — a two-query timestamp pool read after the frame fence, without waiting.
#include "app/viewer/timing.h"

#include <vector>

#include "renderer/vk/check.h"

namespace diffenv {

GpuTimer createGpuTimer(const VulkanContext& ctx) {
  GpuTimer t;
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(ctx.physicalDevice, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(ctx.physicalDevice, &n, families.data());
  if (ctx.queueFamily >= n || families[ctx.queueFamily].timestampValidBits == 0) return t;
  VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
  qi.queryCount = 2;
  VK_CHECK(vkCreateQueryPool(ctx.device, &qi, nullptr, &t.pool));
  t.periodMs = double(ctx.properties.limits.timestampPeriod) * 1e-6;
  return t;
}

void destroyGpuTimer(const VulkanContext& ctx, GpuTimer& t) {
  if (t.pool) vkDestroyQueryPool(ctx.device, t.pool, nullptr);
  t = GpuTimer{};
}

void gpuTimerBegin(GpuTimer& t, VkCommandBuffer cmd) {
  if (!t.pool) return;
  vkCmdResetQueryPool(cmd, t.pool, 0, 2);
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, t.pool, 0);
}

void gpuTimerEnd(GpuTimer& t, VkCommandBuffer cmd) {
  if (!t.pool) return;
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, t.pool, 1);
  t.written = true;
}

double gpuTimerRead(const VulkanContext& ctx, GpuTimer& t) {
  if (!t.pool || !t.written) return -1.0;
  t.written = false;
  uint64_t ts[2] = {0, 0};
  VkResult r =
      vkGetQueryPoolResults(ctx.device, t.pool, 0, 2, sizeof(ts), ts, sizeof(uint64_t), VK_QUERY_RESULT_64_BIT);
  if (r == VK_NOT_READY) return -1.0;
  VK_CHECK(r);
  return ts[1] >= ts[0] ? double(ts[1] - ts[0]) * t.periodMs : -1.0;
}

void pushHistory(std::vector<float>& h, float v, size_t capacity) {
  h.push_back(v);
  if (h.size() > capacity) h.erase(h.begin(), h.begin() + std::ptrdiff_t(h.size() - capacity));
}

}  // namespace diffenv
