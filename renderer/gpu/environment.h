// environment.h — the environment's mip chain as a sampled GPU image (u repeats, v clamps).
#pragma once
#include <vulkan/vulkan.h>

#include "renderer/io/environment.h"
#include "renderer/vk/resources.h"

namespace diffenv {

struct GpuEnvironment {
  Image image;
  VkSampler sampler = VK_NULL_HANDLE;
  int width = 0, height = 0, levels = 0;
};

// RGBA32F with linear filtering when the device supports it, else RGBA16F. Throws InputError when the
// map is larger than the device's maxImageDimension2D.
GpuEnvironment createGpuEnvironment(const VulkanContext& ctx, const Environment& env);
void destroyGpuEnvironment(const VulkanContext& ctx, GpuEnvironment& e);

// IEEE half <-> float (glm::packHalf1x16 / unpackHalf1x16); beyond the half range a float saturates at
// the largest finite half, +-65504.
uint16_t floatToHalf(float f);
float halfToFloat(uint16_t h);

}  // namespace diffenv
