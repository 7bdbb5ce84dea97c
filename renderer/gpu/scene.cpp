// scene.cpp — uploads primitives, roughness textures and per-material descriptor sets.
#include "renderer/gpu/scene.h"

#include <cstring>

#include "renderer/vk/check.h"
#include "renderer/vk/lifetime.h"
#include "shading_params.h"

namespace diffenv {

namespace {

VkSamplerAddressMode addressMode(Wrap w) {
  switch (w) {
    case Wrap::ClampToEdge: return VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    case Wrap::MirroredRepeat: return VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT;
    default: return VK_SAMPLER_ADDRESS_MODE_REPEAT;
  }
}

Buffer uploadBuffer(const VulkanContext& ctx, const void* data, VkDeviceSize size, VkBufferUsageFlags usage) {
  Buffer b = createBuffer(ctx, size, usage | VK_BUFFER_USAGE_TRANSFER_DST_BIT, MemoryKind::DeviceLocal);
  OnFailure undo{[&] { destroyBuffer(ctx, b); }};
  StagingBuffers staging{ctx};
  const Buffer& src = staging.add(data, size);
  submitNow(ctx, [&](VkCommandBuffer cmd) {
    VkBufferCopy copy{0, 0, size};
    vkCmdCopyBuffer(cmd, src.buffer, b.buffer, 1, &copy);
  });
  return b;
}

Image uploadRoughness(const VulkanContext& ctx, const RoughnessTexture& tex) {
  Image img = createImage(ctx, {VK_FORMAT_R8_UNORM, uint32_t(tex.width), uint32_t(tex.height), 1, 1,
                                VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
  OnFailure undo{[&] { destroyImage(ctx, img); }};
  StagingBuffers staging{ctx};
  submitNow(ctx, [&](VkCommandBuffer cmd) {
    transitionImage(cmd, img, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    staging.upload(cmd, img, 0, 0, tex.texels.data(), tex.texels.size());
    transitionImage(cmd, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  });
  return img;
}

}  // namespace

GpuScene createGpuScene(const VulkanContext& ctx, const Scene& scene, VkDescriptorSetLayout materialLayout,
                        const Image& fallback, VkSampler fallbackSampler) {
  GpuScene g;
  OnFailure undo{[&] { destroyGpuScene(ctx, g); }};
  {  // the parts, all undone by destroyGpuScene should one fail
    std::vector<Vertex> vertices;
    std::vector<uint32_t> indices;
    for (const Primitive& p : scene.primitives) {
      if (p.indices.empty()) continue;
      GpuDraw d;
      d.firstIndex = uint32_t(indices.size());
      d.indexCount = uint32_t(p.indices.size());
      d.vertexOffset = int32_t(vertices.size());
      bool valid = p.material >= 0 && p.material < int(scene.materials.size());
      Material m = valid ? scene.materials[p.material] : Material{};
      d.materialSet = valid ? uint32_t(p.material) : uint32_t(scene.materials.size());
      d.roughnessFactor = m.roughnessFactor;
      d.hasTexture = m.roughnessTexture >= 0 && m.roughnessTexture < int(scene.textures.size());
      d.hasUv = p.hasUv;
      d.doubleSided = m.doubleSided;
      d.center = p.bounds.center();
      vertices.insert(vertices.end(), p.vertices.begin(), p.vertices.end());
      indices.insert(indices.end(), p.indices.begin(), p.indices.end());
      g.draws.push_back(d);
    }
    if (!vertices.empty()) {
      g.vertices =
          uploadBuffer(ctx, vertices.data(), vertices.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
      g.indices =
          uploadBuffer(ctx, indices.data(), indices.size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
      g.bytes += g.vertices.size + g.indices.size;
    }
    for (const RoughnessTexture& t : scene.textures) {
      g.textures.push_back(uploadRoughness(ctx, t));
      g.bytes += g.textures.back().bytes;
      SamplerDesc sd;
      sd.mipmap = VK_SAMPLER_MIPMAP_MODE_NEAREST;
      sd.u = addressMode(t.wrapS);
      sd.v = addressMode(t.wrapT);
      sd.maxLod = 0.0f;
      g.samplers.push_back(createSampler(ctx, sd));
    }

    uint32_t setCount = uint32_t(scene.materials.size()) + 1;
    VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, setCount};
    g.pool = createDescriptorPool(ctx, setCount, &size, 1);
    g.materialSets.resize(setCount);
    allocateDescriptorSets(ctx, g.pool, materialLayout, setCount, g.materialSets.data());
    for (uint32_t i = 0; i < setCount; ++i) {
      int tex = i < scene.materials.size() ? scene.materials[i].roughnessTexture : -1;
      bool has = tex >= 0 && tex < int(g.textures.size());
      VkDescriptorImageInfo ii{has ? g.samplers[tex] : fallbackSampler, has ? g.textures[tex].view : fallback.view,
                               VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      w.dstSet = g.materialSets[i];
      w.dstBinding = DE_BINDING_ROUGHNESS_TEX;
      w.descriptorCount = 1;
      w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
      w.pImageInfo = &ii;
      vkUpdateDescriptorSets(ctx.device, 1, &w, 0, nullptr);
    }
  }
  return g;
}

void destroyGpuScene(const VulkanContext& ctx, GpuScene& g) {
  if (g.pool) vkDestroyDescriptorPool(ctx.device, g.pool, nullptr);
  for (VkSampler s : g.samplers) vkDestroySampler(ctx.device, s, nullptr);
  for (Image& i : g.textures) destroyImage(ctx, i);
  destroyBuffer(ctx, g.vertices);
  destroyBuffer(ctx, g.indices);
  g = GpuScene{};
}

}  // namespace diffenv
