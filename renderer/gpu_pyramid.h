// gpu_pyramid.h — builds the roughness pyramid on the GPU (one compute dispatch per level) into an atlas.
#pragma once
#include <vulkan/vulkan.h>

#include "renderer/gpu_environment.h"
#include "renderer/gpu_resources.h"
#include "renderer/pipelines.h"
#include "renderer/pyramid.h"

namespace diffenv {

struct GpuPyramid {
  PyramidLayout layout;
  Image atlas;                         // RGBA16F, sampled bilinearly (levels carry their own borders)
  VkSampler sampler = VK_NULL_HANDLE;
  double buildMs = 0.0;                // GPU time of the build (timestamps), or wall time without them
  VkDeviceSize bytes = 0;              // device memory of the atlas
};

// `frameLayout` is set 0 of the frame (the compute shader reads the environment through it);
// `frameSet` is a set of that layout whose environment binding points at `env`.
GpuPyramid buildGpuPyramid(const VulkanContext& ctx, const PyramidLayout& layout, const GpuEnvironment& env,
                           VkDescriptorSetLayout frameLayout, VkDescriptorSet frameSet);
void destroyGpuPyramid(const VulkanContext& ctx, GpuPyramid& p);

// Host copy of the atlas interior of level k (for tests): RGBA float, width x height.
EnvLevel readbackPyramidLevel(const VulkanContext& ctx, const GpuPyramid& p, uint32_t k);

}  // namespace diffenv
