// pipelines.h — render passes, descriptor/pipeline layouts and the graphics pipelines of one frame.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"
#include "shading_params.h"

namespace diffenv {

// SPIR-V of every stage; embeddedShaders() gives the ones compiled into the binary at build time.
struct ShaderSet {
  std::vector<uint32_t> sceneVert, shadeFrag, backgroundVert, backgroundFrag;
};
ShaderSet embeddedShaders();

inline constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
inline constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

struct Layouts {
  VkDescriptorSetLayout frame = VK_NULL_HANDLE;     // set 0: FrameParams, environment, pyramid
  VkDescriptorSetLayout material = VK_NULL_HANDLE;  // set 1: roughness texture
  VkPipelineLayout pipeline = VK_NULL_HANDLE;       // + DrawParams push constants
  VkRenderPass clearPass = VK_NULL_HANDLE;          // first frame of a running mean: clears colour
  VkRenderPass loadPass = VK_NULL_HANDLE;           // later frames blend into it
};
Layouts createLayouts(const VulkanContext& ctx);
void destroyLayouts(const VulkanContext& ctx, Layouts& l);

// Index [2]: 0 back faces culled (single-sided materials), 1 no culling (double-sided).
// shade[method]: shade.frag with its constant_id 0 (kMethod) specialised to DE_METHOD_* (and the prefiltered
// estimator's corrected frames, DE_METHOD_PREFILTERED_CORRECTED), so the compiler drops the other estimators. That matters on lavapipe, which runs both sides of a branch under a lane
// mask: with the method a uniform, every pixel paid for all four estimators (docs/performance.md).
struct Pipelines {
  VkPipeline depth[2] = {VK_NULL_HANDLE, VK_NULL_HANDLE};  // prepass: depth only, no fragment shader
  VkPipeline shade[DE_SHADE_PIPELINES][2] = {};            // EQUAL depth, blended into the running mean
  VkPipeline background = VK_NULL_HANDLE;                  // far plane, EQUAL depth, blended
};
Pipelines createPipelines(const VulkanContext& ctx, const Layouts& layouts, const ShaderSet& shaders);
void destroyPipelines(const VulkanContext& ctx, Pipelines& p);

}  // namespace diffenv
