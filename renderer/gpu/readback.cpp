// readback.cpp — a staging buffer, a copy, the conversion to float.
#include "renderer/gpu/readback.h"

#include <cstring>
#include <stdexcept>

#include "renderer/gpu/environment.h"
#include "renderer/vk/lifetime.h"

namespace diffenv {

std::vector<float> readbackImage(const VulkanContext& ctx, const Image& img, VkImageLayout layout, VkOffset2D offset,
                                 VkExtent2D extent) {
  const bool half = img.format == VK_FORMAT_R16G16B16A16_SFLOAT;
  if (!half && img.format != VK_FORMAT_R32G32B32A32_SFLOAT)
    throw std::invalid_argument("readbackImage: only RGBA32F and RGBA16F images");
  const size_t texels = size_t(extent.width) * extent.height;
  const VkDeviceSize bytes = VkDeviceSize(texels) * (half ? 8 : 16);
  std::vector<float> out(texels * 4);
  if (texels == 0) return out;
  Owned buf{createBuffer(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::HostVisible),
            [&ctx](Buffer& b) { destroyBuffer(ctx, b); }};
  {
    submitNow(ctx, [&](VkCommandBuffer cmd) {
      if (layout != VK_IMAGE_LAYOUT_GENERAL) transitionImage(cmd, img, layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
      else transitionImage(cmd, img, layout, layout);  // a barrier: earlier writes land first
      const VkImageLayout src = layout == VK_IMAGE_LAYOUT_GENERAL ? layout : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
      VkBufferImageCopy copy{};
      copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      copy.imageOffset = {offset.x, offset.y, 0};
      copy.imageExtent = {extent.width, extent.height, 1};
      vkCmdCopyImageToBuffer(cmd, img.image, src, buf->buffer, 1, &copy);
      if (layout != VK_IMAGE_LAYOUT_GENERAL) transitionImage(cmd, img, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, layout);
    });
    if (half) {
      const uint16_t* h = static_cast<const uint16_t*>(buf->mapped);
      for (size_t i = 0; i < out.size(); ++i) out[i] = halfToFloat(h[i]);
    } else {
      std::memcpy(out.data(), buf->mapped, size_t(bytes));
    }
  }
  return out;
}

}  // namespace diffenv
