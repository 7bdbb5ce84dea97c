// scene.h — the scene model on the GPU: one vertex and one index buffer, draws, roughness textures.
#pragma once
#include <vector>

#include <vulkan/vulkan.h>
#include <glm/glm.hpp>

#include "renderer/core/scene.h"
#include "renderer/vk/resources.h"

namespace diffenv {

struct GpuDraw {
  uint32_t firstIndex = 0;
  uint32_t indexCount = 0;
  int32_t vertexOffset = 0;
  uint32_t materialSet = 0;  // index into GpuScene::materialSets
  float roughnessFactor = 1.0f;
  bool hasTexture = false;
  bool hasUv = false;
  bool doubleSided = false;
  glm::vec3 center{0.0f};
};

struct GpuScene {
  Buffer vertices;
  Buffer indices;
  std::vector<GpuDraw> draws;
  std::vector<Image> textures;
  std::vector<VkSampler> samplers;  // one per texture, with its wrap modes
  VkDescriptorPool pool = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> materialSets;  // one per material, plus the default material last
  VkDeviceSize bytes = 0;
};

// `materialLayout` has one combined image sampler at DE_BINDING_ROUGHNESS_TEX; materials without a
// texture bind `fallback` (a 1x1 white R8 texture with its sampler).
GpuScene createGpuScene(const VulkanContext& ctx, const Scene& scene, VkDescriptorSetLayout materialLayout,
                        const Image& fallback, VkSampler fallbackSampler);
void destroyGpuScene(const VulkanContext& ctx, GpuScene& s);

}  // namespace diffenv
