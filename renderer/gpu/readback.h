// readback.h — copies a rectangle of a colour image to the host: the one readback path (target, pyramid).
#pragma once
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"
#include "renderer/vk/resources.h"

namespace diffenv {

// The texels of `extent` at `offset` of mip 0 / layer 0 as RGBA float, row by row. `img` is an RGBA32F or
// RGBA16F image in `layout` (it is back in that layout afterwards). Waits for the copy.
std::vector<float> readbackImage(const VulkanContext& ctx, const Image& img, VkImageLayout layout, VkOffset2D offset,
                                 VkExtent2D extent);

}  // namespace diffenv
