// pipeline.h — graphics pipeline state in one place: the fixed-function defaults every pipeline here shares
// (triangle lists, one sample, dynamic viewport and scissor, one colour attachment), what differs set by
// the caller; and shader modules that are destroyed once their pipelines exist.
#pragma once
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"
#include "renderer/vk/lifetime.h"

namespace diffenv {

struct GraphicsPipelineDesc {
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkRenderPass renderPass = VK_NULL_HANDLE;
  VkShaderModule vertex = VK_NULL_HANDLE;
  VkShaderModule fragment = VK_NULL_HANDLE;  // VK_NULL_HANDLE: no fragment stage (a depth-only pass)
  const VkSpecializationInfo* fragmentConstants = nullptr;
  std::vector<VkVertexInputBindingDescription> vertexBindings;  // empty: the vertex shader makes its own
  std::vector<VkVertexInputAttributeDescription> vertexAttributes;
  VkCullModeFlags cullMode = VK_CULL_MODE_NONE;
  VkFrontFace frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  bool depthTest = false;  // false: no depth-stencil state (a render pass without a depth attachment)
  bool depthWrite = false;
  VkCompareOp depthCompare = VK_COMPARE_OP_LESS;
  VkPipelineColorBlendAttachmentState blend = {VK_FALSE,
                                               VK_BLEND_FACTOR_ZERO,
                                               VK_BLEND_FACTOR_ZERO,
                                               VK_BLEND_OP_ADD,
                                               VK_BLEND_FACTOR_ZERO,
                                               VK_BLEND_FACTOR_ZERO,
                                               VK_BLEND_OP_ADD,
                                               0xF};  // no blending, RGBA written
  bool dynamicBlendConstants = false;                 // besides the viewport and scissor
};

// Throws VulkanError.
VkPipeline createGraphicsPipeline(const VulkanContext& ctx, const GraphicsPipelineDesc& desc);

// A shader module owned by the scope that builds pipelines from it (it is not needed afterwards).
struct ShaderModuleDestroyer {
  VkDevice device = VK_NULL_HANDLE;
  void operator()(VkShaderModule& m) const {
    if (m) vkDestroyShaderModule(device, m, nullptr);
  }
};
using ShaderModule = Owned<VkShaderModule, ShaderModuleDestroyer>;
// SPIR-V words -> an owned module. Throws VulkanError.
ShaderModule shaderModule(const VulkanContext& ctx, const std::vector<uint32_t>& spirv);

}  // namespace diffenv
