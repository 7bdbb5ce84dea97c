// timing.cpp — a timestamp pool of one frame's stamps, read after the frame fence without waiting.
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
  qi.queryCount = kStampCount;
  VK_CHECK(vkCreateQueryPool(ctx.device, &qi, nullptr, &t.pool));
  t.periodMs = double(ctx.properties.limits.timestampPeriod) * 1e-6;
  return t;
}

void destroyGpuTimer(const VulkanContext& ctx, GpuTimer& t) {
  if (t.pool) vkDestroyQueryPool(ctx.device, t.pool, nullptr);
  t = GpuTimer{};
}

void gpuTimerBegin(GpuTimer& t, VkCommandBuffer cmd) {
  t.written = false;
  if (!t.pool) return;
  vkCmdResetQueryPool(cmd, t.pool, 0, kStampCount);
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, t.pool, kStampBegin);
}

void gpuTimerStamp(GpuTimer& t, VkCommandBuffer cmd, GpuStamp stamp) {
  if (!t.pool) return;
  vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, t.pool, stamp);
  if (stamp == kStampCount - 1) t.written = true;
}

GpuTimes gpuTimerRead(const VulkanContext& ctx, GpuTimer& t) {
  GpuTimes out;
  if (!t.pool || !t.written) return out;
  t.written = false;
  uint64_t ts[kStampCount] = {};
  VkResult r = vkGetQueryPoolResults(ctx.device, t.pool, 0, kStampCount, sizeof(ts), ts, sizeof(uint64_t),
                                     VK_QUERY_RESULT_64_BIT);
  if (r == VK_NOT_READY) return out;
  VK_CHECK(r);
  auto span = [&](uint32_t a, uint32_t b) { return ts[b] >= ts[a] ? double(ts[b] - ts[a]) * t.periodMs : 0.0; };
  out.render = span(kStampBegin, kStampRender);
  out.tonemap = span(kStampRender, kStampTonemap);
  out.overlay = span(kStampTonemap, kStampOverlay);
  return out;
}

void pushHistory(std::vector<float>& h, float v, size_t capacity) {
  h.push_back(v);
  if (h.size() > capacity) h.erase(h.begin(), h.begin() + std::ptrdiff_t(h.size() - capacity));
}

}  // namespace diffenv
