// environment.cpp — uploads every mip level of the environment and creates its sampler.
#include "renderer/gpu/environment.h"

#include <algorithm>
#include <vector>

#include <glm/gtc/packing.hpp>

#include "renderer/core/result.h"
#include "renderer/vk/check.h"
#include "renderer/vk/lifetime.h"

namespace diffenv {

// glm's conversion, clamped to the largest finite half first: a texel brighter than 65504 saturates
// instead of becoming an infinity that bilinear filtering would spread.
uint16_t floatToHalf(float f) { return glm::packHalf1x16(std::clamp(f, -65504.0f, 65504.0f)); }

float halfToFloat(uint16_t h) { return glm::unpackHalf1x16(h); }

GpuEnvironment createGpuEnvironment(const VulkanContext& ctx, const Environment& env) {
  GpuEnvironment g;
  const EnvLevel& top = env.levels.at(0);
  uint32_t maxDim = ctx.properties.limits.maxImageDimension2D;
  if (uint32_t(top.width) > maxDim || uint32_t(top.height) > maxDim)
    throw InputError{env.name + ": " + std::to_string(top.width) + "x" + std::to_string(top.height) +
                     " is larger than this device's maxImageDimension2D (" + std::to_string(maxDim) + ")"};
  const VkFormatFeatureFlags need =
      VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
  bool full = formatSupports(ctx, VK_FORMAT_R32G32B32A32_SFLOAT, need);
  VkFormat format = full ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R16G16B16A16_SFLOAT;
  g.width = top.width;
  g.height = top.height;
  g.levels = int(env.levels.size());
  OnFailure undo{[&] { destroyGpuEnvironment(ctx, g); }};
  g.image = createImage(ctx, {format, uint32_t(top.width), uint32_t(top.height), uint32_t(env.levels.size()), 1,
                              VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
  StagingBuffers staging{ctx};
  submitNow(ctx, [&](VkCommandBuffer cmd) {
    transitionImage(cmd, g.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    for (uint32_t l = 0; l < env.levels.size(); ++l) {
      const std::vector<float>& src = env.levels[l].rgba;
      if (full) {
        staging.upload(cmd, g.image, l, 0, src.data(), src.size() * sizeof(float));
      } else {
        std::vector<uint16_t> half(src.size());
        for (size_t i = 0; i < src.size(); ++i) half[i] = floatToHalf(src[i]);
        staging.upload(cmd, g.image, l, 0, half.data(), half.size() * 2);
      }
    }
    transitionImage(cmd, g.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  });
  g.sampler = createSampler(ctx, SamplerDesc{});
  return g;
}

void destroyGpuEnvironment(const VulkanContext& ctx, GpuEnvironment& g) {
  if (g.sampler) vkDestroySampler(ctx.device, g.sampler, nullptr);
  destroyImage(ctx, g.image);
  g = GpuEnvironment{};
}

}  // namespace diffenv
