// resources.h — buffers, images and samplers with their memory (plain structs, create/destroy pairs), staging uploads.
#pragma once
#include <cstdint>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"

namespace diffenv {

struct Buffer {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkDeviceSize size = 0;
  void* mapped = nullptr;  // host-visible buffers stay mapped
};

struct Image {
  VkImage image = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  VkImageView view = VK_NULL_HANDLE;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0, mipLevels = 1, layers = 1;
  VkDeviceSize bytes = 0;  // device memory size
};

enum class MemoryKind { DeviceLocal, HostVisible };

Buffer createBuffer(const VulkanContext& ctx, VkDeviceSize size, VkBufferUsageFlags usage, MemoryKind kind);
void destroyBuffer(const VulkanContext& ctx, Buffer& b);

struct ImageDesc {
  VkFormat format;
  uint32_t width, height;
  uint32_t mipLevels = 1;
  uint32_t layers = 1;
  VkImageUsageFlags usage;
  VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT;
  VkImageViewType viewType = VK_IMAGE_VIEW_TYPE_2D;
};
Image createImage(const VulkanContext& ctx, const ImageDesc& desc);
void destroyImage(const VulkanContext& ctx, Image& img);

// The host-visible buffers an upload copies from: they must outlive the submission that records the
// copies, and all go when this object does (on success and on an exception alike).
class StagingBuffers {
 public:
  explicit StagingBuffers(const VulkanContext& ctx) : ctx_(ctx) {}
  ~StagingBuffers();
  StagingBuffers(const StagingBuffers&) = delete;
  StagingBuffers& operator=(const StagingBuffers&) = delete;

  // A new staging buffer holding `bytes`; returns it for a copy the caller records.
  const Buffer& add(const void* bytes, VkDeviceSize size);
  // Records the copy of `bytes` into mip `level` / array `layer` of `img`, which must be in
  // TRANSFER_DST_OPTIMAL.
  void upload(VkCommandBuffer cmd, const Image& img, uint32_t level, uint32_t layer, const void* bytes,
              VkDeviceSize size);

 private:
  const VulkanContext& ctx_;
  std::vector<Buffer> buffers_;
};

// Full-subresource layout transition with a conservative barrier.
void transitionImage(VkCommandBuffer cmd, const Image& img, VkImageLayout from, VkImageLayout to,
                     VkImageAspectFlags aspect = VK_IMAGE_ASPECT_COLOR_BIT);

// True when `format` supports `features` for optimally tiled images on this device.
bool formatSupports(const VulkanContext& ctx, VkFormat format, VkFormatFeatureFlags features);

struct SamplerDesc {
  VkFilter filter = VK_FILTER_LINEAR;
  VkSamplerMipmapMode mipmap = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  VkSamplerAddressMode u = VK_SAMPLER_ADDRESS_MODE_REPEAT, v = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  float maxLod = VK_LOD_CLAMP_NONE;
};
VkSampler createSampler(const VulkanContext& ctx, const SamplerDesc& desc);

// SPIR-V words -> a shader module (the caller destroys it once its pipelines exist).
VkShaderModule createShaderModule(const VulkanContext& ctx, const uint32_t* code, size_t bytes);
// A pipeline layout of `setCount` set layouts and one push-constant range.
VkPipelineLayout createPipelineLayout(const VulkanContext& ctx, const VkDescriptorSetLayout* sets, uint32_t setCount,
                                      VkPushConstantRange push);

}  // namespace diffenv
