// render_pass_test.cpp — the builder gives the attachments and dependencies of a pass written by hand; on a
// device, a pass and framebuffer from it clear an image to the colour asked for, without a validation message.
#include "renderer/vk/render_pass.h"

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "renderer/vk/lifetime.h"
#include "renderer/vk/resources.h"
#include "renderer/vk/test_context.h"

namespace diffenv {
namespace {

bool sameAttachment(const VkAttachmentDescription& a, const VkAttachmentDescription& b) {
  return a.flags == b.flags && a.format == b.format && a.samples == b.samples && a.loadOp == b.loadOp &&
         a.storeOp == b.storeOp && a.stencilLoadOp == b.stencilLoadOp && a.stencilStoreOp == b.stencilStoreOp &&
         a.initialLayout == b.initialLayout && a.finalLayout == b.finalLayout;
}

bool sameDependency(const VkSubpassDependency& a, const VkSubpassDependency& b) {
  return a.srcSubpass == b.srcSubpass && a.dstSubpass == b.dstSubpass && a.srcStageMask == b.srcStageMask &&
         a.dstStageMask == b.dstStageMask && a.srcAccessMask == b.srcAccessMask && a.dstAccessMask == b.dstAccessMask &&
         a.dependencyFlags == b.dependencyFlags;
}

TEST(RenderPassBuilder, GivesThePassWrittenByHand) {
  // The renderer's first-frame pass as renderer/gpu/pipelines.cpp wrote it before the builder.
  VkAttachmentDescription att[2]{};
  att[0].format = VK_FORMAT_R32G32B32A32_SFLOAT;
  att[0].samples = VK_SAMPLE_COUNT_1_BIT;
  att[0].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  att[0].storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  att[0].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  att[0].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[0].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  att[0].finalLayout = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
  att[1].format = VK_FORMAT_D32_SFLOAT;
  att[1].samples = VK_SAMPLE_COUNT_1_BIT;
  att[1].loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  att[1].storeOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[1].stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  att[1].stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att[1].initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  att[1].finalLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  VkSubpassDependency deps[2]{};
  deps[0].srcSubpass = VK_SUBPASS_EXTERNAL;
  deps[0].dstSubpass = 0;
  deps[0].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
  deps[0].dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[0].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[0].dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].srcSubpass = 0;
  deps[1].dstSubpass = VK_SUBPASS_EXTERNAL;
  deps[1].srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  deps[1].dstStageMask = VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT;
  deps[1].srcAccessMask = VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  deps[1].dstAccessMask = VK_ACCESS_SHADER_READ_BIT;

  RenderPassBuilder b;
  b.color(VK_FORMAT_R32G32B32A32_SFLOAT, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_IMAGE_LAYOUT_UNDEFINED,
          VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL)
      .depth(VK_FORMAT_D32_SFLOAT, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_ATTACHMENT_STORE_OP_DONT_CARE,
             VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL)
      .dependencyIn(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT)
      .dependencyOut(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                     VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  ASSERT_EQ(b.attachments().size(), 2u);
  ASSERT_EQ(b.dependencies().size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_TRUE(sameAttachment(b.attachments()[i], att[i])) << "attachment " << i;
    EXPECT_TRUE(sameDependency(b.dependencies()[i], deps[i])) << "dependency " << i;
  }
  EXPECT_THROW(b.depth(VK_FORMAT_D32_SFLOAT, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_ATTACHMENT_STORE_OP_DONT_CARE,
                       VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
               std::logic_error);
}

// The pass clears a 4x2 image and leaves it ready for a copy; the copy reads the clear colour everywhere.
TEST(RenderPassBuilder, APassAndFramebufferFromItClearAnImage) {
  Owned ctx{createContext(testContextOptions()), destroyContext};
  const VulkanContext& c = *ctx;
  const int messages = validationMessageCount();
  const uint32_t w = 4, h = 2;
  Owned image{createImage(c, {VK_FORMAT_R32G32B32A32_SFLOAT, w, h, 1, 1,
                              VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}),
              [&c](Image& i) { destroyImage(c, i); }};
  Owned pass{RenderPassBuilder{}
                 .color(VK_FORMAT_R32G32B32A32_SFLOAT, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_IMAGE_LAYOUT_UNDEFINED,
                        VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL)
                 .dependencyOut(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                                VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT)
                 .build(c),
             [&c](VkRenderPass p) { vkDestroyRenderPass(c.device, p, nullptr); }};
  Owned framebuffer{createFramebuffer(c, *pass, {image->view}, {w, h}),
                    [&c](VkFramebuffer f) { vkDestroyFramebuffer(c.device, f, nullptr); }};
  const VkDeviceSize bytes = VkDeviceSize(w) * h * 16;
  Owned out{createBuffer(c, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::HostVisible),
            [&c](Buffer& b) { destroyBuffer(c, b); }};
  submitNow(c, [&](VkCommandBuffer cmd) {
    VkClearValue clear;
    clear.color = {{0.25f, 0.5f, 2.0f, 1.0f}};
    VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
    bi.renderPass = *pass;
    bi.framebuffer = *framebuffer;
    bi.renderArea = {{0, 0}, {w, h}};
    bi.clearValueCount = 1;
    bi.pClearValues = &clear;
    vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
    vkCmdEndRenderPass(cmd);
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
    copy.imageExtent = {w, h, 1};
    vkCmdCopyImageToBuffer(cmd, image->image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, out->buffer, 1, &copy);
  });
  std::vector<float> texels(size_t(w) * h * 4);
  std::memcpy(texels.data(), out->mapped, size_t(bytes));
  for (size_t i = 0; i < texels.size(); i += 4) {
    EXPECT_EQ(texels[i + 0], 0.25f) << "texel " << i / 4;
    EXPECT_EQ(texels[i + 1], 0.5f) << "texel " << i / 4;
    EXPECT_EQ(texels[i + 2], 2.0f) << "texel " << i / 4;
    EXPECT_EQ(texels[i + 3], 1.0f) << "texel " << i / 4;
  }
  EXPECT_EQ(validationMessageCount(), messages);
}

}  // namespace
}  // namespace diffenv
