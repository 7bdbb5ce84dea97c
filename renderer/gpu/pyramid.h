// pyramid.h — builds the roughness pyramid on the GPU, band by band of compute dispatches, into an atlas.
#pragma once
#include <vulkan/vulkan.h>

#include "renderer/cpu/pyramid.h"
#include "renderer/gpu/environment.h"
#include "renderer/gpu/pipelines.h"
#include "renderer/vk/resources.h"

namespace diffenv {

// The compute objects of a build in progress.
struct PyramidBuilder {
  VkDescriptorSetLayout atlasLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet atlasSet = VK_NULL_HANDLE;
  VkQueryPool timestamps = VK_NULL_HANDLE;
  uint32_t level = 1;  // next level to build
  uint32_t row = 0;    // next row of that level (border included)
};

struct GpuPyramid {
  PyramidLayout layout;
  Image atlas;  // RGBA16F, sampled bilinearly (levels carry their own borders)
  VkSampler sampler = VK_NULL_HANDLE;
  double buildMs = 0.0;    // GPU time of the build so far (timestamps), or wall time without them
  VkDeviceSize bytes = 0;  // device memory of the atlas
  bool complete = false;
  PyramidBuilder builder;  // released when complete
};

// Starts a build: allocates the atlas and the compute pipeline. `frameLayout` is set 0 of the frame
// (the compute shader reads the environment through it); `frameSet` is a set of that layout whose
// environment binding points at the environment being prefiltered.
GpuPyramid beginGpuPyramid(const VulkanContext& ctx, const PyramidLayout& layout, VkDescriptorSetLayout frameLayout);

// Runs bands of rows until the pyramid is complete or about `budgetMs` of work was submitted (a
// negative budget builds everything). Returns true when complete.
bool stepGpuPyramid(const VulkanContext& ctx, GpuPyramid& p, const GpuEnvironment& env, VkDescriptorSet frameSet,
                    double budgetMs);

void destroyGpuPyramid(const VulkanContext& ctx, GpuPyramid& p);

// Host copy of the atlas interior of level k (for tests): RGBA float, width x height.
EnvLevel readbackPyramidLevel(const VulkanContext& ctx, const GpuPyramid& p, uint32_t k);

}  // namespace diffenv
