// descriptors_test.cpp — the layout builder gives the bindings written by hand and the pool sizes they need;
// the writer's writes point at what was given, however many; on a device, both are used without a
// validation message.
#include "renderer/vk/descriptors.h"

#include <gtest/gtest.h>

#include <string>

#include "renderer/vk/check.h"
#include "renderer/vk/lifetime.h"
#include "renderer/vk/resources.h"
#include "renderer/vk/test_context.h"

namespace diffenv {
namespace {

bool sameBinding(const VkDescriptorSetLayoutBinding& a, const VkDescriptorSetLayoutBinding& b) {
  return a.binding == b.binding && a.descriptorType == b.descriptorType && a.descriptorCount == b.descriptorCount &&
         a.stageFlags == b.stageFlags && a.pImmutableSamplers == b.pImmutableSamplers;
}

TEST(DescriptorLayoutBuilder, GivesTheBindingsWrittenByHand) {
  const VkShaderStageFlags all =
      VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT | VK_SHADER_STAGE_COMPUTE_BIT;
  // The frame set as renderer/gpu/pipelines.cpp wrote it before the builder.
  const VkDescriptorSetLayoutBinding byHand[4] = {
      {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, all, nullptr},
      {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, all, nullptr},
      {2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, all, nullptr},
      {3, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, 1, all, nullptr},
  };
  DescriptorLayoutBuilder b;
  b.add(0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, all)
      .add(1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, all)
      .add(2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, all)
      .add(3, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, all);
  ASSERT_EQ(b.bindings().size(), 4u);
  for (size_t i = 0; i < 4; ++i) EXPECT_TRUE(sameBinding(b.bindings()[i], byHand[i])) << "binding " << i;
}

TEST(DescriptorLayoutBuilder, PoolSizesCountEveryDescriptorOfEverySet) {
  DescriptorLayoutBuilder b;
  b.add(0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT)
      .add(1, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT)
      .add(2, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT)
      .add(3, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT);
  const std::vector<VkDescriptorPoolSize> sizes = b.poolSizes(5);  // one entry per type, first use first
  ASSERT_EQ(sizes.size(), 2u);
  EXPECT_EQ(sizes[0].type, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER);
  EXPECT_EQ(sizes[0].descriptorCount, 15u);
  EXPECT_EQ(sizes[1].type, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER);
  EXPECT_EQ(sizes[1].descriptorCount, 5u);
  EXPECT_TRUE(DescriptorLayoutBuilder{}.poolSizes(3).empty());
}

TEST(DescriptorWriter, WritesPointAtWhatWasGivenHoweverMany) {
  const VkSampler sampler = reinterpret_cast<VkSampler>(uintptr_t(0x51));
  const VkBuffer buffer = reinterpret_cast<VkBuffer>(uintptr_t(0xB0));
  const VkDescriptorSet set = reinterpret_cast<VkDescriptorSet>(uintptr_t(0x5E7));
  DescriptorWriter w;
  // Enough writes that a vector of infos would have moved its first elements (the writes point into them).
  for (uint32_t i = 0; i < 200; ++i) {
    const VkImageView view = reinterpret_cast<VkImageView>(uintptr_t(0x1000 + i));
    if (i % 2) w.buffer(i, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, buffer, 16 * i, 64);
    else w.sampledImage(i, sampler, view);
  }
  w.storageImage(200, reinterpret_cast<VkImageView>(uintptr_t(0x2000)));
  const std::vector<VkWriteDescriptorSet> writes = w.writesFor(set);
  ASSERT_EQ(writes.size(), 201u);
  for (uint32_t i = 0; i < 200; ++i) {
    const VkWriteDescriptorSet& x = writes[i];
    EXPECT_EQ(x.sType, VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET);
    EXPECT_EQ(x.dstSet, set);
    EXPECT_EQ(x.dstBinding, i);
    EXPECT_EQ(x.dstArrayElement, 0u);
    EXPECT_EQ(x.descriptorCount, 1u);
    if (i % 2) {
      EXPECT_EQ(x.descriptorType, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER);
      ASSERT_NE(x.pBufferInfo, nullptr);
      EXPECT_EQ(x.pImageInfo, nullptr);
      EXPECT_EQ(x.pBufferInfo->buffer, buffer);
      EXPECT_EQ(x.pBufferInfo->offset, 16u * i);
      EXPECT_EQ(x.pBufferInfo->range, 64u);
    } else {
      EXPECT_EQ(x.descriptorType, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER);
      ASSERT_NE(x.pImageInfo, nullptr);
      EXPECT_EQ(x.pBufferInfo, nullptr);
      EXPECT_EQ(x.pImageInfo->sampler, sampler);
      EXPECT_EQ(x.pImageInfo->imageView, reinterpret_cast<VkImageView>(uintptr_t(0x1000 + i)));
      EXPECT_EQ(x.pImageInfo->imageLayout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    }
  }
  EXPECT_EQ(writes[200].descriptorType, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE);
  EXPECT_EQ(writes[200].pImageInfo->sampler, VK_NULL_HANDLE);
  EXPECT_EQ(writes[200].pImageInfo->imageLayout, VK_IMAGE_LAYOUT_GENERAL);
}

TEST(DescriptorWriter, UpdatesASetOfTheBuildersLayoutOnADevice) {
  Owned ctx{createContext(testContextOptions()), destroyContext};
  const int messages = validationMessageCount();
  DescriptorLayoutBuilder b;
  b.add(0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, VK_SHADER_STAGE_FRAGMENT_BIT)
      .add(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT);
  const VulkanContext& c = *ctx;
  Owned layout{b.build(c), [&c](VkDescriptorSetLayout l) { vkDestroyDescriptorSetLayout(c.device, l, nullptr); }};
  Owned pool{createDescriptorPool(c, b, 2),
             [&c](VkDescriptorPool p) { vkDestroyDescriptorPool(c.device, p, nullptr); }};
  Owned ubo{createBuffer(c, 256, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryKind::HostVisible),
            [&c](Buffer& x) { destroyBuffer(c, x); }};
  Owned ssbo{createBuffer(c, 256, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryKind::HostVisible),
             [&c](Buffer& x) { destroyBuffer(c, x); }};
  VkDescriptorSet sets[2];
  allocateDescriptorSets(c, *pool, *layout, 2, sets);  // the pool holds exactly two
  for (VkDescriptorSet s : sets)
    DescriptorWriter{}
        .buffer(0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, ubo->buffer, 0, 64)
        .buffer(1, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, ssbo->buffer, 0, VK_WHOLE_SIZE)
        .update(c, s);
  EXPECT_EQ(validationMessageCount(), messages);
}

}  // namespace
}  // namespace diffenv
