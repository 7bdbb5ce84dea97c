// scene.h — the scene model on the GPU: vertex, tangent and index buffers, draws, material textures and sets.
#pragma once
#include <functional>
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
  uint32_t tangentOffset = 0;  // first element in GpuScene::tangents (normal-mapped draws)
  uint32_t uv1Offset = 0;      // first element in GpuScene::uv1 (draws with a second UV set)
  uint32_t materialSet = 0;    // index into GpuScene::materialSets
  float roughnessFactor = 1.0f;
  bool hasTexture = false;
  bool hasUv = false;
  bool doubleSided = false;
  bool normalMapped = false;  // the material has a normal map and the primitive its tangents
  bool uv1 = false;           // the primitive carries TEXCOORD_1 (Primitive::uv1)
  glm::vec3 center{0.0f};
};

struct GpuScene {
  Buffer vertices;
  Buffer indices;
  Buffer tangents;     // Primitive::tangents of the normal-mapped draws, one after the other
  Buffer uv1;          // Primitive::uv1 of the draws with a second UV set, one after the other
  Buffer noTangent;    // 16 zero bytes: the zero-stride tangent and TEXCOORD_1 bindings of the other draws
  Buffer materialUbo;  // gpu::MaterialParams per material set, materialStride apart
  VkDeviceSize materialStride = 0;
  std::vector<GpuDraw> draws;
  std::vector<Image> textures;
  std::vector<VkSampler> samplers;  // one per texture, with its wrap modes
  Image flatNormal;                 // 1x1 (0.5, 0.5, 1): materials without a normal map
  Image white;                      // 1x1 sRGB white: materials without a base colour texture
  VkDescriptorPool pool = VK_NULL_HANDLE;
  std::vector<VkDescriptorSet> materialSets;  // one per material, plus the default material last
  VkDeviceSize bytes = 0;
};

// The vertex streams of the scene's pipelines, as GpuScene holds them and recordDraws binds them: binding
// kVertexBinding the Vertex array (scene.vert's locations 0-2), binding kTangentBinding the tangents of a
// normal-mapped draw (location 3), binding kUv1Binding the TEXCOORD_1 of a draw that reads it (location 4);
// a draw without them gets one zero constant (stride 0) there, so that one vertex shader serves all.
inline constexpr uint32_t kVertexBinding = 0, kTangentBinding = 1, kUv1Binding = 2;
struct VertexInput {
  std::vector<VkVertexInputBindingDescription> bindings;
  std::vector<VkVertexInputAttributeDescription> attributes;
};
VertexInput sceneVertexInput(bool normalMapped, bool uv1);

// `materialLayout` has the bindings DE_BINDING_ROUGHNESS_TEX, _MATERIAL, _NORMAL_TEX and _BASECOLOR_TEX;
// materials without a roughness texture bind `fallback` (a 1x1 white R8 texture with its sampler).
GpuScene createGpuScene(const VulkanContext& ctx, const Scene& scene, VkDescriptorSetLayout materialLayout,
                        const Image& fallback, VkSampler fallbackSampler);
void destroyGpuScene(const VulkanContext& ctx, GpuScene& s);

// Records every draw of `s` (the render pass, frame set and viewport already set). A draw is normal-mapped
// where `normalMaps` is on and GpuDraw::normalMapped; `pipeline` gives its pipeline (normal-mapped, second
// UV set, double-sided); `material`: bind the draw's material set (set 1); `frame`: DrawParams::frame.x.
// Normal-mapped draws read their tangents at binding 1, draws with TEXCOORD_1 that at binding 2, the others
// a constant.
void recordDraws(VkCommandBuffer cmd, const GpuScene& s, VkPipelineLayout layout, bool normalMaps,
                 const std::function<VkPipeline(bool normalMapped, bool uv1, bool doubleSided)>& pipeline,
                 bool material, uint32_t frame);

}  // namespace diffenv
