// scene.cpp — uploads primitives, tangents, material textures and parameters, per-material descriptor sets; records draws.
#include "renderer/gpu/scene.h"

#include <algorithm>
#include <cstring>

#include "renderer/gpu/pipelines.h"
#include "renderer/vk/check.h"
#include "renderer/vk/descriptors.h"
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

// Roughness: R8_UNORM. Normal maps and base colour: R16G16B16A16_UNORM, normal maps as c x 257 (= c / 255
// exactly) and base colour already decoded to linear (srgbToLinear16), because lavapipe filters 8-bit
// textures to 8-bit results: a mirror turns the normal map's 1/255 into visible error, and 8-bit linear
// loses the darks (docs/numerics.md, "Normal maps"). Without 16-bit filtering, R8G8B8A8_UNORM / _SRGB.
bool wideTextures(const VulkanContext& ctx) {
  return formatSupports(ctx, VK_FORMAT_R16G16B16A16_UNORM, VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT);
}

VkFormat formatOf(const Texture& tex, bool wide) {
  if (tex.channels != 4) return VK_FORMAT_R8_UNORM;
  if (wide) return VK_FORMAT_R16G16B16A16_UNORM;
  return tex.srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
}

Image uploadTexture(const VulkanContext& ctx, const Texture& tex, bool wide) {
  const VkFormat format = formatOf(tex, wide);
  Image img = createImage(ctx, {format, uint32_t(tex.width), uint32_t(tex.height), 1, 1,
                                VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
  OnFailure undo{[&] { destroyImage(ctx, img); }};
  std::vector<uint16_t> texels16;
  if (format == VK_FORMAT_R16G16B16A16_UNORM) {
    texels16.resize(tex.texels.size());
    for (size_t i = 0; i < texels16.size(); ++i) {
      const uint8_t c = tex.texels[i];
      texels16[i] = tex.srgb && i % 4 != 3 ? srgbToLinear16(c) : uint16_t(c * 257);  // alpha is linear
    }
  }
  StagingBuffers staging{ctx};
  submitNow(ctx, [&](VkCommandBuffer cmd) {
    transitionImage(cmd, img, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    if (!texels16.empty()) staging.upload(cmd, img, 0, 0, texels16.data(), texels16.size() * 2);
    else staging.upload(cmd, img, 0, 0, tex.texels.data(), tex.texels.size());
    transitionImage(cmd, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  });
  return img;
}

Texture constantTexture(uint8_t r, uint8_t g, uint8_t b, bool srgb) {
  Texture t;
  t.width = t.height = 1;
  t.channels = 4;
  t.srgb = srgb;
  t.texels = {r, g, b, 255};
  return t;
}

gpu::vec4 row(const glm::vec3& r) { return gpu::vec4(r, 0.0f); }

gpu::MaterialParams materialParams(const Material& m) {
  gpu::MaterialParams p{};
  p.roughnessUv[0] = row(m.roughnessUv.row0), p.roughnessUv[1] = row(m.roughnessUv.row1);
  p.normalUv[0] = row(m.normalUv.row0), p.normalUv[1] = row(m.normalUv.row1);
  p.baseColorUv[0] = row(m.baseColorUv.row0), p.baseColorUv[1] = row(m.baseColorUv.row1);
  p.baseColor = m.baseColorFactor;
  p.normal = gpu::vec4(m.normalScale, 0.0f, 0.0f, 0.0f);
  p.texCoord = gpu::vec4(float(m.roughnessSet), float(m.normalSet), float(m.baseColorSet), 0.0f);
  p.roughness = gpu::vec4(m.roughnessOffset, 0.0f, 0.0f, 0.0f);
  return p;
}

// The scene's primitives one after the other, as the GPU buffers hold them.
struct SceneGeometry {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;
  std::vector<glm::vec4> tangents;  // of the normal-mapped draws only
  std::vector<glm::vec2> uv1;       // TEXCOORD_1 of the draws that read it only
};

// A primitive's draw, its material resolved (an invalid index draws with the default material, last).
GpuDraw drawOf(const Scene& scene, const Primitive& p, const SceneGeometry& before) {
  GpuDraw d;
  d.firstIndex = uint32_t(before.indices.size());
  d.indexCount = uint32_t(p.indices.size());
  d.vertexOffset = int32_t(before.vertices.size());
  const bool valid = p.material >= 0 && p.material < int(scene.materials.size());
  const Material m = valid ? scene.materials[p.material] : Material{};
  d.materialSet = valid ? uint32_t(p.material) : uint32_t(scene.materials.size());
  d.roughnessFactor = m.roughnessFactor;
  d.hasTexture = m.roughnessTexture >= 0 && m.roughnessTexture < int(scene.textures.size());
  d.hasUv = p.hasUv;
  d.doubleSided = m.doubleSided;
  d.normalMapped =
      m.normalTexture >= 0 && m.normalTexture < int(scene.textures.size()) && p.tangents.size() == p.vertices.size();
  d.tangentOffset = uint32_t(before.tangents.size());
  d.uv1 = p.uv1.size() == p.vertices.size() && !p.uv1.empty();
  d.uv1Offset = uint32_t(before.uv1.size());
  d.center = p.bounds.center();
  return d;
}

SceneGeometry gatherDraws(const Scene& scene, std::vector<GpuDraw>& draws) {
  SceneGeometry geo;
  for (const Primitive& p : scene.primitives) {
    if (p.indices.empty()) continue;
    const GpuDraw d = drawOf(scene, p, geo);
    if (d.normalMapped) geo.tangents.insert(geo.tangents.end(), p.tangents.begin(), p.tangents.end());
    if (d.uv1) geo.uv1.insert(geo.uv1.end(), p.uv1.begin(), p.uv1.end());
    geo.vertices.insert(geo.vertices.end(), p.vertices.begin(), p.vertices.end());
    geo.indices.insert(geo.indices.end(), p.indices.begin(), p.indices.end());
    draws.push_back(d);
  }
  return geo;
}

void uploadGeometry(const VulkanContext& ctx, GpuScene& g, const SceneGeometry& geo) {
  if (!geo.vertices.empty()) {
    g.vertices =
        uploadBuffer(ctx, geo.vertices.data(), geo.vertices.size() * sizeof(Vertex), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    g.indices =
        uploadBuffer(ctx, geo.indices.data(), geo.indices.size() * sizeof(uint32_t), VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
    g.bytes += g.vertices.size + g.indices.size;
  }
  if (!geo.tangents.empty()) {
    g.tangents = uploadBuffer(ctx, geo.tangents.data(), geo.tangents.size() * sizeof(glm::vec4),
                              VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    g.bytes += g.tangents.size;
  }
  if (!geo.uv1.empty()) {
    g.uv1 = uploadBuffer(ctx, geo.uv1.data(), geo.uv1.size() * sizeof(glm::vec2), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
    g.bytes += g.uv1.size;
  }
  const glm::vec4 zero(0.0f);
  g.noTangent = uploadBuffer(ctx, &zero, sizeof(zero), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT);
}

// The scene's textures with a sampler each (their wrap modes), and the 1x1 stand-ins for missing ones.
void uploadTextures(const VulkanContext& ctx, GpuScene& g, const Scene& scene) {
  const bool wide = wideTextures(ctx);
  g.flatNormal = uploadTexture(ctx, constantTexture(128, 128, 255, false), wide);
  g.white = uploadTexture(ctx, constantTexture(255, 255, 255, true), wide);
  for (const Texture& t : scene.textures) {
    g.textures.push_back(uploadTexture(ctx, t, wide));
    g.bytes += g.textures.back().bytes;
    SamplerDesc sd;
    sd.mipmap = VK_SAMPLER_MIPMAP_MODE_NEAREST;
    sd.u = addressMode(t.wrapS);
    sd.v = addressMode(t.wrapT);
    sd.maxLod = 0.0f;
    g.samplers.push_back(createSampler(ctx, sd));
  }
}

// Material i of the sets (the last one: the default material).
Material materialOf(const Scene& scene, uint32_t i) {
  return i < scene.materials.size() ? scene.materials[i] : Material{};
}

// Every set's MaterialParams in one uniform buffer, materialStride apart.
void uploadMaterials(const VulkanContext& ctx, GpuScene& g, const Scene& scene, uint32_t setCount) {
  const VkDeviceSize align = std::max<VkDeviceSize>(ctx.properties.limits.minUniformBufferOffsetAlignment, 16);
  g.materialStride = (sizeof(gpu::MaterialParams) + align - 1) / align * align;
  std::vector<unsigned char> params(size_t(g.materialStride * setCount), 0);
  for (uint32_t i = 0; i < setCount; ++i) {
    const gpu::MaterialParams p = materialParams(materialOf(scene, i));
    std::memcpy(&params[size_t(i * g.materialStride)], &p, sizeof(p));
  }
  g.materialUbo = uploadBuffer(ctx, params.data(), params.size(), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
  g.bytes += g.materialUbo.size;
}

void writeMaterialSets(const VulkanContext& ctx, GpuScene& g, const Scene& scene, uint32_t setCount,
                       VkDescriptorSetLayout materialLayout, const Image& fallback, VkSampler fallbackSampler) {
  g.pool = createDescriptorPool(ctx, materialSetBindings(), setCount);
  g.materialSets.resize(setCount);
  allocateDescriptorSets(ctx, g.pool, materialLayout, setCount, g.materialSets.data());
  for (uint32_t i = 0; i < setCount; ++i) {
    const Material m = materialOf(scene, i);
    DescriptorWriter w;
    auto image = [&](uint32_t binding, int tex, const Image& none) {  // a missing texture: `none`
      const bool has = tex >= 0 && tex < int(g.textures.size());
      w.sampledImage(binding, has ? g.samplers[size_t(tex)] : fallbackSampler,
                     has ? g.textures[size_t(tex)].view : none.view);
    };
    image(DE_BINDING_ROUGHNESS_TEX, m.roughnessTexture, fallback);
    image(DE_BINDING_NORMAL_TEX, m.normalTexture, g.flatNormal);
    image(DE_BINDING_BASECOLOR_TEX, m.baseColorTexture, g.white);
    w.buffer(DE_BINDING_MATERIAL, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, g.materialUbo.buffer, i * g.materialStride,
             sizeof(gpu::MaterialParams));
    w.update(ctx, g.materialSets[i]);
  }
}

}  // namespace

VertexInput sceneVertexInput(bool normalMapped, bool uv1) {
  VertexInput v;
  // Binding 1: the tangents of a normal-mapped draw, binding 2: TEXCOORD_1 of a draw that reads it; else one
  // constant (stride 0): one vertex shader for all.
  v.bindings = {{kVertexBinding, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX},
                {kTangentBinding, normalMapped ? uint32_t(sizeof(glm::vec4)) : 0u, VK_VERTEX_INPUT_RATE_VERTEX},
                {kUv1Binding, uv1 ? uint32_t(sizeof(glm::vec2)) : 0u, VK_VERTEX_INPUT_RATE_VERTEX}};
  // The locations of scene.vert's inputs.
  v.attributes = {
      {0, kVertexBinding, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(offsetof(Vertex, position))},
      {1, kVertexBinding, VK_FORMAT_R32G32B32_SFLOAT, uint32_t(offsetof(Vertex, normal))},
      {2, kVertexBinding, VK_FORMAT_R32G32_SFLOAT, uint32_t(offsetof(Vertex, uv))},
      {3, kTangentBinding, VK_FORMAT_R32G32B32A32_SFLOAT, 0},
      {4, kUv1Binding, VK_FORMAT_R32G32_SFLOAT, 0},
  };
  return v;
}

GpuScene createGpuScene(const VulkanContext& ctx, const Scene& scene, VkDescriptorSetLayout materialLayout,
                        const Image& fallback, VkSampler fallbackSampler) {
  GpuScene g;
  OnFailure undo{[&] { destroyGpuScene(ctx, g); }};  // every step's parts, should a later one fail
  uploadGeometry(ctx, g, gatherDraws(scene, g.draws));
  uploadTextures(ctx, g, scene);
  const uint32_t setCount = uint32_t(scene.materials.size()) + 1;  // the default material last
  uploadMaterials(ctx, g, scene, setCount);
  writeMaterialSets(ctx, g, scene, setCount, materialLayout, fallback, fallbackSampler);
  return g;
}

void destroyGpuScene(const VulkanContext& ctx, GpuScene& g) {
  if (g.pool) vkDestroyDescriptorPool(ctx.device, g.pool, nullptr);
  for (VkSampler s : g.samplers) vkDestroySampler(ctx.device, s, nullptr);
  for (Image& i : g.textures) destroyImage(ctx, i);
  destroyImage(ctx, g.flatNormal);
  destroyImage(ctx, g.white);
  destroyBuffer(ctx, g.vertices);
  destroyBuffer(ctx, g.indices);
  destroyBuffer(ctx, g.tangents);
  destroyBuffer(ctx, g.uv1);
  destroyBuffer(ctx, g.noTangent);
  destroyBuffer(ctx, g.materialUbo);
  g = GpuScene{};
}

void recordDraws(VkCommandBuffer cmd, const GpuScene& s, VkPipelineLayout layout, bool normalMaps,
                 const std::function<VkPipeline(bool, bool, bool)>& pipeline, bool material, uint32_t frame) {
  if (s.draws.empty()) return;
  vkCmdBindIndexBuffer(cmd, s.indices.buffer, 0, VK_INDEX_TYPE_UINT32);
  VkPipeline bound = VK_NULL_HANDLE;
  bool plainBound = false;  // the whole vertex buffer at binding 0 and the constant at bindings 1 and 2
  for (const GpuDraw& d : s.draws) {
    const bool nm = normalMaps && d.normalMapped;
    VkPipeline p = pipeline(nm, d.uv1, d.doubleSided);
    if (p != bound) vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, bound = p);
    int32_t vertexOffset = d.vertexOffset;
    if (nm || d.uv1) {
      // Every stream starts at the draw's first vertex: tangents and TEXCOORD_1 are stored for the draws that
      // read them only.
      VkBuffer buffers[3] = {s.vertices.buffer, nm ? s.tangents.buffer : s.noTangent.buffer,
                             d.uv1 ? s.uv1.buffer : s.noTangent.buffer};
      VkDeviceSize offsets[3] = {VkDeviceSize(d.vertexOffset) * sizeof(Vertex),
                                 nm ? VkDeviceSize(d.tangentOffset) * sizeof(glm::vec4) : 0,
                                 d.uv1 ? VkDeviceSize(d.uv1Offset) * sizeof(glm::vec2) : 0};
      vkCmdBindVertexBuffers(cmd, 0, 3, buffers, offsets);
      vertexOffset = 0;
      plainBound = false;
    } else if (!plainBound) {
      VkBuffer buffers[3] = {s.vertices.buffer, s.noTangent.buffer, s.noTangent.buffer};
      VkDeviceSize offsets[3] = {0, 0, 0};
      vkCmdBindVertexBuffers(cmd, 0, 3, buffers, offsets);
      plainBound = true;
    }
    gpu::DrawParams dp{};
    dp.material =
        glm::vec4(d.roughnessFactor, d.hasTexture ? 1.0f : 0.0f, d.hasUv ? 1.0f : 0.0f, d.doubleSided ? 1.0f : 0.0f);
    dp.center = glm::vec4(d.center, 0.0f);
    dp.frame = glm::uvec4(frame, 0u, 0u, 0u);
    vkCmdPushConstants(cmd, layout, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(dp), &dp);
    if (material)
      vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, layout, 1, 1, &s.materialSets[d.materialSet], 0,
                              nullptr);
    vkCmdDrawIndexed(cmd, d.indexCount, 1, d.firstIndex, vertexOffset, 0);
  }
}

}  // namespace diffenv
