// render_pass.cpp — fills VkRenderPassCreateInfo from a RenderPassBuilder; framebuffers.
#include "renderer/vk/render_pass.h"

#include <stdexcept>

#include "renderer/vk/check.h"

namespace diffenv {

namespace {

// One sample; the stencil is never used.
VkAttachmentDescription attachment(VkFormat format, VkAttachmentLoadOp load, VkAttachmentStoreOp store,
                                   VkImageLayout initial, VkImageLayout final) {
  VkAttachmentDescription a{};
  a.format = format;
  a.samples = VK_SAMPLE_COUNT_1_BIT;
  a.loadOp = load;
  a.storeOp = store;
  a.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  a.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  a.initialLayout = initial;
  a.finalLayout = final;
  return a;
}

}  // namespace

RenderPassBuilder& RenderPassBuilder::color(VkFormat format, VkAttachmentLoadOp load, VkImageLayout initial,
                                            VkImageLayout final, VkAttachmentStoreOp store) {
  attachments_.push_back(attachment(format, load, store, initial, final));
  return *this;
}

RenderPassBuilder& RenderPassBuilder::depth(VkFormat format, VkAttachmentLoadOp load, VkAttachmentStoreOp store,
                                            VkImageLayout initial, VkImageLayout final) {
  if (depthIndex_ >= 0) throw std::logic_error("RenderPassBuilder: a second depth attachment");
  depthIndex_ = int(attachments_.size());
  attachments_.push_back(attachment(format, load, store, initial, final));
  return *this;
}

RenderPassBuilder& RenderPassBuilder::dependencyIn(VkPipelineStageFlags srcStages, VkAccessFlags srcAccess,
                                                   VkPipelineStageFlags dstStages, VkAccessFlags dstAccess) {
  dependencies_.push_back({VK_SUBPASS_EXTERNAL, 0, srcStages, dstStages, srcAccess, dstAccess, 0});
  return *this;
}

RenderPassBuilder& RenderPassBuilder::dependencyOut(VkPipelineStageFlags srcStages, VkAccessFlags srcAccess,
                                                    VkPipelineStageFlags dstStages, VkAccessFlags dstAccess) {
  dependencies_.push_back({0, VK_SUBPASS_EXTERNAL, srcStages, dstStages, srcAccess, dstAccess, 0});
  return *this;
}

VkRenderPass RenderPassBuilder::build(const VulkanContext& ctx) const {
  std::vector<VkAttachmentReference> colors;
  for (uint32_t i = 0; i < attachments_.size(); ++i)
    if (int(i) != depthIndex_) colors.push_back({i, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL});
  const VkAttachmentReference depth{uint32_t(depthIndex_), VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = uint32_t(colors.size());
  sub.pColorAttachments = colors.data();
  sub.pDepthStencilAttachment = depthIndex_ >= 0 ? &depth : nullptr;
  VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  ci.attachmentCount = uint32_t(attachments_.size());
  ci.pAttachments = attachments_.data();
  ci.subpassCount = 1;
  ci.pSubpasses = &sub;
  ci.dependencyCount = uint32_t(dependencies_.size());
  ci.pDependencies = dependencies_.data();
  VkRenderPass pass;
  VK_CHECK(vkCreateRenderPass(ctx.device, &ci, nullptr, &pass));
  return pass;
}

VkFramebuffer createFramebuffer(const VulkanContext& ctx, VkRenderPass pass, std::initializer_list<VkImageView> views,
                                VkExtent2D extent) {
  VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
  fi.renderPass = pass;
  fi.attachmentCount = uint32_t(views.size());
  fi.pAttachments = views.begin();
  fi.width = extent.width;
  fi.height = extent.height;
  fi.layers = 1;
  VkFramebuffer fb;
  VK_CHECK(vkCreateFramebuffer(ctx.device, &fi, nullptr, &fb));
  return fb;
}

}  // namespace diffenv
