// resources.cpp — memory-type choice, buffer/image/sampler creation and staging uploads.
#include "renderer/vk/resources.h"

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

#include "renderer/vk/check.h"
#include "renderer/vk/lifetime.h"

namespace diffenv {

namespace {

uint32_t findMemoryType(const VulkanContext& ctx, uint32_t typeBits, VkMemoryPropertyFlags want) {
  for (uint32_t i = 0; i < ctx.memory.memoryTypeCount; ++i)
    if ((typeBits & (1u << i)) && (ctx.memory.memoryTypes[i].propertyFlags & want) == want) return i;
  throw VulkanError("no Vulkan memory type with properties " + std::to_string(want), VK_ERROR_OUT_OF_DEVICE_MEMORY);
}

}  // namespace

Buffer createBuffer(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind) {
  Buffer b;
  OnFailure undo{[&] { destroyBuffer(ctx, b); }};
  b.size = size;
  VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
  bi.size = size;
  bi.usage = usage;
  bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  VK_CHECK(vkCreateBuffer(ctx.device, &bi, nullptr, &b.buffer));
  VkMemoryRequirements req;
  vkGetBufferMemoryRequirements(ctx.device, b.buffer, &req);
  VkMemoryPropertyFlags want = kind == MemoryKind::HostVisible
                                   ? VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT
                                   : VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT;
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = findMemoryType(ctx, req.memoryTypeBits, want);
  VK_CHECK(vkAllocateMemory(ctx.device, &ai, nullptr, &b.memory));
  VK_CHECK(vkBindBufferMemory(ctx.device, b.buffer, b.memory, 0));
  if (kind == MemoryKind::HostVisible) VK_CHECK(vkMapMemory(ctx.device, b.memory, 0, VK_WHOLE_SIZE, 0, &b.mapped));
  return b;
}

void destroyBuffer(const VulkanContext& ctx, Buffer& b) {
  if (b.buffer) vkDestroyBuffer(ctx.device, b.buffer, nullptr);
  if (b.memory) vkFreeMemory(ctx.device, b.memory, nullptr);  // unmaps implicitly
  b = Buffer{};
}

Image createImage(const VulkanContext& ctx, const ImageDesc& desc) {
  Image img;
  img.format = desc.format;
  img.width = desc.width;
  img.height = desc.height;
  img.mipLevels = desc.mipLevels;
  img.layers = desc.layers;
  VkImageCreateInfo ii{VK_STRUCTURE_TYPE_IMAGE_CREATE_INFO};
  ii.imageType = VK_IMAGE_TYPE_2D;
  ii.format = desc.format;
  ii.extent = {desc.width, desc.height, 1};
  ii.mipLevels = desc.mipLevels;
  ii.arrayLayers = desc.layers;
  ii.samples = VK_SAMPLE_COUNT_1_BIT;
  ii.tiling = VK_IMAGE_TILING_OPTIMAL;
  ii.usage = desc.usage;
  ii.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ii.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  OnFailure undo{[&] { destroyImage(ctx, img); }};
  VK_CHECK(vkCreateImage(ctx.device, &ii, nullptr, &img.image));
  VkMemoryRequirements req;
  vkGetImageMemoryRequirements(ctx.device, img.image, &req);
  VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
  ai.allocationSize = req.size;
  ai.memoryTypeIndex = findMemoryType(ctx, req.memoryTypeBits, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT);
  VK_CHECK(vkAllocateMemory(ctx.device, &ai, nullptr, &img.memory));
  VK_CHECK(vkBindImageMemory(ctx.device, img.image, img.memory, 0));
  img.bytes = req.size;
  VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
  vi.image = img.image;
  vi.viewType = desc.viewType;
  vi.format = desc.format;
  vi.subresourceRange = {desc.aspect, 0, desc.mipLevels, 0, desc.layers};
  VK_CHECK(vkCreateImageView(ctx.device, &vi, nullptr, &img.view));
  return img;
}

void destroyImage(const VulkanContext& ctx, Image& img) {
  if (img.view) vkDestroyImageView(ctx.device, img.view, nullptr);
  if (img.image) vkDestroyImage(ctx.device, img.image, nullptr);
  if (img.memory) vkFreeMemory(ctx.device, img.memory, nullptr);
  img = Image{};
}

StagingBuffers::~StagingBuffers() {
  for (Buffer& b : buffers_) destroyBuffer(ctx_, b);
}

const Buffer& StagingBuffers::add(const void* bytes, VkDeviceSize size) {
  buffers_.reserve(buffers_.size() + 1);  // so that the push below cannot throw and lose the buffer
  Buffer b = createBuffer(ctx_, size, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryKind::HostVisible);
  std::memcpy(b.mapped, bytes, size_t(size));
  buffers_.push_back(b);
  return buffers_.back();
}

void StagingBuffers::upload(VkCommandBuffer cmd, const Image& img, uint32_t level, uint32_t layer, const void* bytes,
                            VkDeviceSize size) {
  const Buffer& staging = add(bytes, size);
  VkBufferImageCopy copy{};
  copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, layer, 1};
  copy.imageExtent = {std::max(1u, img.width >> level), std::max(1u, img.height >> level), 1};
  vkCmdCopyBufferToImage(cmd, staging.buffer, img.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
}

void transitionImage(VkCommandBuffer cmd, const Image& img, VkImageLayout from, VkImageLayout to,
                     VkImageAspectFlags aspect) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
  b.dstAccessMask = VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = img.image;
  b.subresourceRange = {aspect, 0, VK_REMAINING_MIP_LEVELS, 0, VK_REMAINING_ARRAY_LAYERS};
  vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, 0, 0, nullptr, 0,
                       nullptr, 1, &b);
}

bool formatSupports(const VulkanContext& ctx, VkFormat format, VkFormatFeatureFlags features) {
  VkFormatProperties p;
  vkGetPhysicalDeviceFormatProperties(ctx.physicalDevice, format, &p);
  return (p.optimalTilingFeatures & features) == features;
}

VkSampler createSampler(const VulkanContext& ctx, const SamplerDesc& desc) {
  VkSamplerCreateInfo si{VK_STRUCTURE_TYPE_SAMPLER_CREATE_INFO};
  si.magFilter = si.minFilter = desc.filter;
  si.mipmapMode = desc.mipmap;
  si.addressModeU = desc.u;
  si.addressModeV = desc.v;
  si.addressModeW = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  si.maxLod = desc.maxLod;
  VkSampler s;
  VK_CHECK(vkCreateSampler(ctx.device, &si, nullptr, &s));
  return s;
}

VkShaderModule createShaderModule(const VulkanContext& ctx, const uint32_t* code, size_t bytes) {
  VkShaderModuleCreateInfo ci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  ci.codeSize = bytes;
  ci.pCode = code;
  VkShaderModule m;
  VK_CHECK(vkCreateShaderModule(ctx.device, &ci, nullptr, &m));
  return m;
}

VkPipelineLayout createPipelineLayout(const VulkanContext& ctx, const VkDescriptorSetLayout* sets, uint32_t setCount,
                                      VkPushConstantRange push) {
  VkPipelineLayoutCreateInfo pi{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pi.setLayoutCount = setCount;
  pi.pSetLayouts = sets;
  pi.pushConstantRangeCount = 1;
  pi.pPushConstantRanges = &push;
  VkPipelineLayout layout;
  VK_CHECK(vkCreatePipelineLayout(ctx.device, &pi, nullptr, &layout));
  return layout;
}

}  // namespace diffenv
