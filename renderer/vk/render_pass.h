// render_pass.h — render passes of one graphics subpass, built attachment by attachment (in the style of
// pipeline.h's GraphicsPipelineDesc), and the framebuffers that pair one with its image views.
#pragma once
#include <cstdint>
#include <initializer_list>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"

namespace diffenv {

// Attachments in the order they are added (a framebuffer's views follow it); the subpass writes every
// colour attachment, in that order, and the depth attachment if there is one. One sample, stencil unused.
//   VkRenderPass pass = RenderPassBuilder{}
//       .color(format, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR)
//       .dependencyIn(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0,
//                     VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT)
//       .build(ctx);
class RenderPassBuilder {
 public:
  RenderPassBuilder& color(VkFormat format, VkAttachmentLoadOp load, VkImageLayout initial, VkImageLayout final,
                           VkAttachmentStoreOp store = VK_ATTACHMENT_STORE_OP_STORE);
  // At most one.
  RenderPassBuilder& depth(VkFormat format, VkAttachmentLoadOp load, VkAttachmentStoreOp store, VkImageLayout initial,
                           VkImageLayout final);
  // What must happen before the subpass (from VK_SUBPASS_EXTERNAL) and what waits for it (to EXTERNAL).
  RenderPassBuilder& dependencyIn(VkPipelineStageFlags srcStages, VkAccessFlags srcAccess,
                                  VkPipelineStageFlags dstStages, VkAccessFlags dstAccess);
  RenderPassBuilder& dependencyOut(VkPipelineStageFlags srcStages, VkAccessFlags srcAccess,
                                   VkPipelineStageFlags dstStages, VkAccessFlags dstAccess);

  const std::vector<VkAttachmentDescription>& attachments() const { return attachments_; }
  const std::vector<VkSubpassDependency>& dependencies() const { return dependencies_; }
  // Throws VulkanError (or std::logic_error for a second depth attachment). The caller destroys it
  // (vkDestroyRenderPass).
  VkRenderPass build(const VulkanContext& ctx) const;

 private:
  std::vector<VkAttachmentDescription> attachments_;
  std::vector<VkSubpassDependency> dependencies_;
  int depthIndex_ = -1;
};

// A framebuffer of `pass` over `views` (in the pass's attachment order), one layer. Throws VulkanError.
// The caller destroys it (vkDestroyFramebuffer).
VkFramebuffer createFramebuffer(const VulkanContext& ctx, VkRenderPass pass, std::initializer_list<VkImageView> views,
                                VkExtent2D extent);

}  // namespace diffenv
