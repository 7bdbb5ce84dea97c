// descriptors.h — descriptor-set layouts built binding by binding, the pools and sets drawn from them, and
// descriptor writes collected and applied in one call (in the style of vkguide's DescriptorLayoutBuilder
// and DescriptorWriter).
#pragma once
#include <cstdint>
#include <deque>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"

namespace diffenv {

// The bindings of one set layout, one descriptor each:
//   DescriptorLayoutBuilder b;
//   b.add(0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT)
//    .add(1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT);
//   VkDescriptorSetLayout layout = b.build(ctx);
//   VkDescriptorPool pool = createDescriptorPool(ctx, b, sets);  // room for `sets` sets of it
class DescriptorLayoutBuilder {
 public:
  DescriptorLayoutBuilder& add(uint32_t binding, VkDescriptorType type, VkShaderStageFlags stages);
  const std::vector<VkDescriptorSetLayoutBinding>& bindings() const { return bindings_; }
  // What `sets` sets of this layout need from a pool: one entry per descriptor type, in order of first use.
  std::vector<VkDescriptorPoolSize> poolSizes(uint32_t sets) const;
  // Throws VulkanError. The caller destroys it (vkDestroyDescriptorSetLayout).
  VkDescriptorSetLayout build(const VulkanContext& ctx) const;

 private:
  std::vector<VkDescriptorSetLayoutBinding> bindings_;
};

// A descriptor pool for `maxSets` sets drawing on `sizes`. Throws VulkanError.
VkDescriptorPool createDescriptorPool(const VulkanContext& ctx, uint32_t maxSets, const VkDescriptorPoolSize* sizes,
                                      uint32_t sizeCount, VkDescriptorPoolCreateFlags flags = 0);
// A pool that holds exactly `sets` sets of `layout`.
VkDescriptorPool createDescriptorPool(const VulkanContext& ctx, const DescriptorLayoutBuilder& layout, uint32_t sets);
// `count` sets of one layout from `pool`. Throws VulkanError.
void allocateDescriptorSets(const VulkanContext& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout,
                            uint32_t count, VkDescriptorSet* out);

// Descriptor writes for one set, applied together by update():
//   DescriptorWriter w;
//   w.buffer(0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, ubo.buffer, 0, sizeof(Params))
//    .sampledImage(1, sampler, image.view);
//   w.update(ctx, set);
// The writer keeps the image and buffer infos the writes point to, so it must outlive update().
class DescriptorWriter {
 public:
  DescriptorWriter& image(uint32_t binding, VkDescriptorType type, VkSampler sampler, VkImageView view,
                          VkImageLayout layout);
  // A combined image sampler read in SHADER_READ_ONLY_OPTIMAL.
  DescriptorWriter& sampledImage(uint32_t binding, VkSampler sampler, VkImageView view);
  // A storage image in GENERAL.
  DescriptorWriter& storageImage(uint32_t binding, VkImageView view);
  DescriptorWriter& buffer(uint32_t binding, VkDescriptorType type, VkBuffer buffer, VkDeviceSize offset,
                           VkDeviceSize range);
  // The writes so far, aimed at `set` (what update() applies in one call).
  std::vector<VkWriteDescriptorSet> writesFor(VkDescriptorSet set) const;
  void update(const VulkanContext& ctx, VkDescriptorSet set) const;

 private:
  std::deque<VkDescriptorImageInfo> images_;  // a deque: the writes keep pointers into it
  std::deque<VkDescriptorBufferInfo> buffers_;
  std::vector<VkWriteDescriptorSet> writes_;
};

}  // namespace diffenv
