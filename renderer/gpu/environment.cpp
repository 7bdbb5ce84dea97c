// environment.cpp — uploads every mip level of the environment and creates its sampler.
#include "renderer/gpu/environment.h"

#include <cmath>
#include <cstring>
#include <vector>

#include "renderer/core/result.h"
#include "renderer/vk/check.h"

namespace diffenv {

uint16_t floatToHalf(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  uint32_t sign = (x >> 16) & 0x8000u;
  uint32_t absx = x & 0x7fffffffu;
  if (absx >= 0x7f800000u) return uint16_t(sign | (absx > 0x7f800000u ? 0x7e00u : 0x7bffu));  // NaN, Inf->max
  if (absx >= 0x477ff000u) return uint16_t(sign | 0x7bffu);                                   // overflow
  if (absx < 0x33000000u) return uint16_t(sign);                                              // underflow to 0
  int exp = int(absx >> 23) - 127 + 15;
  uint32_t mant = absx & 0x7fffffu;
  if (exp <= 0) {  // subnormal half
    mant |= 0x800000u;
    int shift = 14 - exp;
    uint32_t half = mant >> shift;
    uint32_t rem = mant & ((1u << shift) - 1), mid = 1u << (shift - 1);
    if (rem > mid || (rem == mid && (half & 1u))) ++half;
    return uint16_t(sign | half);
  }
  uint32_t half = (uint32_t(exp) << 10) | (mant >> 13);
  uint32_t rem = mant & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (half & 1u))) ++half;
  return uint16_t(sign | half);
}

float halfToFloat(uint16_t h) {
  uint32_t sign = uint32_t(h & 0x8000u) << 16;
  uint32_t exp = (h >> 10) & 0x1fu, mant = h & 0x3ffu;
  uint32_t bits;
  if (exp == 0) {
    if (mant == 0) {
      bits = sign;
    } else {  // subnormal: renormalise
      int e = -1;
      do {
        mant <<= 1;
        ++e;
      } while (!(mant & 0x400u));
      bits = sign | (uint32_t(127 - 15 - e) << 23) | ((mant & 0x3ffu) << 13);
    }
  } else if (exp == 31) {
    bits = sign | 0x7f800000u | (mant << 13);
  } else {
    bits = sign | ((exp + 127 - 15) << 23) | (mant << 13);
  }
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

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
