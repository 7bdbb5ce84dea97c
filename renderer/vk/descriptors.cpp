// descriptors.cpp — set layouts, pools and sets, and descriptor writes: every such Vulkan call of the project.
#include "renderer/vk/descriptors.h"

#include <algorithm>

#include "renderer/vk/check.h"

namespace diffenv {

DescriptorLayoutBuilder& DescriptorLayoutBuilder::add(uint32_t binding, VkDescriptorType type,
                                                      VkShaderStageFlags stages) {
  bindings_.push_back({binding, type, 1, stages, nullptr});
  return *this;
}

std::vector<VkDescriptorPoolSize> DescriptorLayoutBuilder::poolSizes(uint32_t sets) const {
  std::vector<VkDescriptorPoolSize> sizes;
  for (const VkDescriptorSetLayoutBinding& b : bindings_) {
    auto it = std::find_if(sizes.begin(), sizes.end(),
                           [&](const VkDescriptorPoolSize& s) { return s.type == b.descriptorType; });
    if (it == sizes.end()) sizes.push_back({b.descriptorType, b.descriptorCount * sets});
    else it->descriptorCount += b.descriptorCount * sets;
  }
  return sizes;
}

VkDescriptorSetLayout DescriptorLayoutBuilder::build(const VulkanContext& ctx) const {
  VkDescriptorSetLayoutCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  ci.bindingCount = uint32_t(bindings_.size());
  ci.pBindings = bindings_.data();
  VkDescriptorSetLayout layout;
  VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &ci, nullptr, &layout));
  return layout;
}

VkDescriptorPool createDescriptorPool(const VulkanContext& ctx, uint32_t maxSets, const VkDescriptorPoolSize* sizes,
                                      uint32_t sizeCount, VkDescriptorPoolCreateFlags flags) {
  VkDescriptorPoolCreateInfo pi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  pi.flags = flags;
  pi.maxSets = maxSets;
  pi.poolSizeCount = sizeCount;
  pi.pPoolSizes = sizes;
  VkDescriptorPool pool;
  VK_CHECK(vkCreateDescriptorPool(ctx.device, &pi, nullptr, &pool));
  return pool;
}

VkDescriptorPool createDescriptorPool(const VulkanContext& ctx, const DescriptorLayoutBuilder& layout, uint32_t sets) {
  const std::vector<VkDescriptorPoolSize> sizes = layout.poolSizes(sets);
  return createDescriptorPool(ctx, sets, sizes.data(), uint32_t(sizes.size()));
}

void allocateDescriptorSets(const VulkanContext& ctx, VkDescriptorPool pool, VkDescriptorSetLayout layout,
                            uint32_t count, VkDescriptorSet* out) {
  std::vector<VkDescriptorSetLayout> layouts(count, layout);
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pool;
  ai.descriptorSetCount = count;
  ai.pSetLayouts = layouts.data();
  VK_CHECK(vkAllocateDescriptorSets(ctx.device, &ai, out));
}

namespace {

VkWriteDescriptorSet writeOf(uint32_t binding, VkDescriptorType type) {
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstBinding = binding;
  w.descriptorCount = 1;
  w.descriptorType = type;
  return w;
}

}  // namespace

DescriptorWriter& DescriptorWriter::image(uint32_t binding, VkDescriptorType type, VkSampler sampler, VkImageView view,
                                          VkImageLayout layout) {
  VkWriteDescriptorSet& w = writes_.emplace_back(writeOf(binding, type));
  w.pImageInfo = &images_.emplace_back(VkDescriptorImageInfo{sampler, view, layout});
  return *this;
}

DescriptorWriter& DescriptorWriter::sampledImage(uint32_t binding, VkSampler sampler, VkImageView view) {
  return image(binding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, sampler, view,
               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
}

DescriptorWriter& DescriptorWriter::storageImage(uint32_t binding, VkImageView view) {
  return image(binding, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_NULL_HANDLE, view, VK_IMAGE_LAYOUT_GENERAL);
}

DescriptorWriter& DescriptorWriter::buffer(uint32_t binding, VkDescriptorType type, VkBuffer buffer,
                                           VkDeviceSize offset, VkDeviceSize range) {
  VkWriteDescriptorSet& w = writes_.emplace_back(writeOf(binding, type));
  w.pBufferInfo = &buffers_.emplace_back(VkDescriptorBufferInfo{buffer, offset, range});
  return *this;
}

std::vector<VkWriteDescriptorSet> DescriptorWriter::writesFor(VkDescriptorSet set) const {
  std::vector<VkWriteDescriptorSet> writes = writes_;
  for (VkWriteDescriptorSet& w : writes) w.dstSet = set;
  return writes;
}

void DescriptorWriter::update(const VulkanContext& ctx, VkDescriptorSet set) const {
  const std::vector<VkWriteDescriptorSet> writes = writesFor(set);
  vkUpdateDescriptorSets(ctx.device, uint32_t(writes.size()), writes.data(), 0, nullptr);
}

}  // namespace diffenv
