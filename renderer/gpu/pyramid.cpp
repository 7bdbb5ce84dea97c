// pyramid.cpp — the prefilter compute pipeline, the banded dispatches of each level and their timing.
#include "renderer/gpu/pyramid.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <iterator>

#include "prefilter.comp.h"
#include "renderer/vk/check.h"
#include "shading_params.h"

namespace diffenv {

namespace {

void releaseBuilder(const VulkanContext& ctx, PyramidBuilder& c) {
  if (c.timestamps) vkDestroyQueryPool(ctx.device, c.timestamps, nullptr);
  if (c.pool) vkDestroyDescriptorPool(ctx.device, c.pool, nullptr);
  if (c.pipeline) vkDestroyPipeline(ctx.device, c.pipeline, nullptr);
  if (c.layout) vkDestroyPipelineLayout(ctx.device, c.layout, nullptr);
  if (c.atlasLayout) vkDestroyDescriptorSetLayout(ctx.device, c.atlasLayout, nullptr);
  c = PyramidBuilder{};
}

void createBuilder(const VulkanContext& ctx, VkDescriptorSetLayout frameLayout, const Image& atlas, PyramidBuilder& c) {
  VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = 1;
  li.pBindings = &b;
  VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &li, nullptr, &c.atlasLayout));
  VkDescriptorSetLayout sets[2] = {frameLayout, c.atlasLayout};
  VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::PrefilterParams)};
  c.layout = createPipelineLayout(ctx, sets, 2, push);

  VkShaderModule module = createShaderModule(ctx, spv_prefilter_comp, sizeof(spv_prefilter_comp));
  VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  ci.stage = {
      VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, module, "main"};
  ci.layout = c.layout;
  VkResult r = vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &ci, nullptr, &c.pipeline);
  vkDestroyShaderModule(ctx.device, module, nullptr);
  VK_CHECK(r);

  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, 1};
  c.pool = createDescriptorPool(ctx, 1, &size, 1);
  allocateDescriptorSets(ctx, c.pool, c.atlasLayout, 1, &c.atlasSet);
  VkDescriptorImageInfo ii{VK_NULL_HANDLE, atlas.view, VK_IMAGE_LAYOUT_GENERAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = c.atlasSet;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_IMAGE;
  w.pImageInfo = &ii;
  vkUpdateDescriptorSets(ctx.device, 1, &w, 0, nullptr);
  if (ctx.properties.limits.timestampComputeAndGraphics) {
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = 2;
    VK_CHECK(vkCreateQueryPool(ctx.device, &qi, nullptr, &c.timestamps));
  }
}

// Rows of one band: about 2^18 environment lookups, so a band takes milliseconds, not seconds.
uint32_t bandRows(const PyramidLevel& l) {
  uint64_t perRow = uint64_t(l.width + 2) * l.rings * l.ringPoints;
  uint64_t rows = std::max<uint64_t>(8, (uint64_t(1) << 18) / std::max<uint64_t>(perRow, 1));
  return uint32_t(std::min<uint64_t>((rows + 7) / 8 * 8, l.height + 2));
}

}  // namespace

GpuPyramid beginGpuPyramid(const VulkanContext& ctx, const PyramidLayout& layout, VkDescriptorSetLayout frameLayout) {
  GpuPyramid p;
  p.layout = layout;
  uint32_t maxDim = ctx.properties.limits.maxImageDimension2D;
  if (layout.atlasWidth > maxDim || layout.atlasHeight > maxDim)
    throw VulkanError("roughness pyramid atlas " + std::to_string(layout.atlasWidth) + "x" +
                          std::to_string(layout.atlasHeight) + " exceeds maxImageDimension2D",
                      VK_ERROR_FORMAT_NOT_SUPPORTED);
  try {
    p.atlas = createImage(ctx, {VK_FORMAT_R16G16B16A16_SFLOAT, layout.atlasWidth, layout.atlasHeight, 1, 1,
                                VK_IMAGE_USAGE_STORAGE_BIT | VK_IMAGE_USAGE_SAMPLED_BIT |
                                    VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
    p.bytes = p.atlas.bytes;
    SamplerDesc sd;
    sd.mipmap = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sd.u = sd.v = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    sd.maxLod = 0.0f;
    p.sampler = createSampler(ctx, sd);
    createBuilder(ctx, frameLayout, p.atlas, p.builder);
    submitNow(ctx, [&](VkCommandBuffer cmd) {
      transitionImage(cmd, p.atlas, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL);
      VkClearColorValue zero{};
      VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      vkCmdClearColorImage(cmd, p.atlas.image, VK_IMAGE_LAYOUT_GENERAL, &zero, 1, &all);
    });
  } catch (...) {
    destroyGpuPyramid(ctx, p);
    throw;
  }
  return p;
}

bool stepGpuPyramid(const VulkanContext& ctx, GpuPyramid& p, const GpuEnvironment& env, VkDescriptorSet frameSet,
                    double budgetMs) {
  PyramidBuilder& c = p.builder;
  auto start = std::chrono::steady_clock::now();
  while (!p.complete) {
    if (c.level >= p.layout.levels.size()) {
      submitNow(ctx, [&](VkCommandBuffer cmd) {
        transitionImage(cmd, p.atlas, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
      });
      releaseBuilder(ctx, c);
      p.complete = true;
      break;
    }
    if (budgetMs >= 0.0 &&
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() >= budgetMs)
      break;
    const PyramidLevel& l = p.layout.levels[c.level];
    uint32_t rows = std::min(bandRows(l), l.height + 2 - c.row);
    auto t0 = std::chrono::steady_clock::now();
    submitNow(ctx, [&](VkCommandBuffer cmd) {
      if (c.timestamps) {
        vkCmdResetQueryPool(cmd, c.timestamps, 0, 2);
        vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, c.timestamps, 0);
      }
      vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, c.pipeline);
      VkDescriptorSet sets[2] = {frameSet, c.atlasSet};
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, c.layout, 0, 2, sets, 0, nullptr);
      gpu::PrefilterParams pp{};
      pp.rect = glm::vec4(float(l.x0 - 1), float(l.y0 - 1), float(l.width), float(l.height));
      pp.kernel = glm::vec4(float(l.t), float(l.rings), float(l.ringPoints), float(p.layout.lodBias));
      pp.source = glm::vec4(float(env.width), float(env.height), float(c.row), 0.0f);
      vkCmdPushConstants(cmd, c.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(pp), &pp);
      vkCmdDispatch(cmd, (l.width + 2 + 7) / 8, (rows + 7) / 8, 1);
      if (c.timestamps) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, c.timestamps, 1);
    });
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (c.timestamps) {
      uint64_t ts[2];
      VK_CHECK(vkGetQueryPoolResults(ctx.device, c.timestamps, 0, 2, sizeof(ts), ts, 8,
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
      ms = double(ts[1] - ts[0]) * ctx.properties.limits.timestampPeriod * 1e-6;
    }
    p.buildMs += ms;
    c.row += rows;
    if (c.row >= l.height + 2) {
      c.row = 0;
      c.level++;
    }
  }
  return p.complete;
}

void destroyGpuPyramid(const VulkanContext& ctx, GpuPyramid& p) {
  releaseBuilder(ctx, p.builder);
  if (p.sampler) vkDestroySampler(ctx.device, p.sampler, nullptr);
  destroyImage(ctx, p.atlas);
  p = GpuPyramid{};
}

EnvLevel readbackPyramidLevel(const VulkanContext& ctx, const GpuPyramid& p, uint32_t k) {
  const PyramidLevel& l = p.layout.levels.at(k);
  EnvLevel out;
  out.width = int(l.width);
  out.height = int(l.height);
  VkDeviceSize bytes = VkDeviceSize(l.width) * l.height * 8;
  Buffer buf = createBuffer(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::HostVisible);
  try {
    submitNow(ctx, [&](VkCommandBuffer cmd) {
      transitionImage(cmd, p.atlas, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
      VkBufferImageCopy copy{};
      copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      copy.imageOffset = {int32_t(l.x0), int32_t(l.y0), 0};
      copy.imageExtent = {l.width, l.height, 1};
      vkCmdCopyImageToBuffer(cmd, p.atlas.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, buf.buffer, 1, &copy);
      transitionImage(cmd, p.atlas, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    });
    const uint16_t* h = static_cast<const uint16_t*>(buf.mapped);
    out.rgba.resize(size_t(l.width) * l.height * 4);
    for (size_t i = 0; i < out.rgba.size(); ++i) out.rgba[i] = halfToFloat(h[i]);
  } catch (...) {
    destroyBuffer(ctx, buf);
    throw;
  }
  destroyBuffer(ctx, buf);
  return out;
}

}  // namespace diffenv
