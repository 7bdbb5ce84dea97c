// pipelines.cpp — the depth prepass, shading and background pipelines, blending into the running mean.
#include "renderer/gpu/pipelines.h"

#include <algorithm>
#include <iterator>

#include "background.frag.h"
#include "background.vert.h"
#include "renderer/core/scene.h"
#include "renderer/gpu/scene.h"
#include "renderer/vk/check.h"
#include "renderer/vk/lifetime.h"
#include "renderer/vk/pipeline.h"
#include "renderer/vk/render_pass.h"
#include "renderer/vk/resources.h"
#include "scene.vert.h"
#include "shade.frag.h"
#include "shading_params.h"

namespace diffenv {

namespace {

template <size_t N>
std::vector<uint32_t> words(const uint32_t (&a)[N]) {
  return std::vector<uint32_t>(std::begin(a), std::end(a));
}

// The running mean's pass: colour cleared (the first frame into a new target) or loaded, depth cleared.
VkRenderPass makeRenderPass(const VulkanContext& ctx, bool clearColor) {
  return RenderPassBuilder{}
      .color(kColorFormat, clearColor ? VK_ATTACHMENT_LOAD_OP_CLEAR : VK_ATTACHMENT_LOAD_OP_LOAD,
             clearColor ? VK_IMAGE_LAYOUT_UNDEFINED : VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
             VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL)
      .depth(kDepthFormat, VK_ATTACHMENT_LOAD_OP_CLEAR, VK_ATTACHMENT_STORE_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED,
             VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL)
      // In: the previous frame's blend writes, depth writes, transfers or shader reads of the target.
      .dependencyIn(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT |
                        VK_PIPELINE_STAGE_TRANSFER_BIT | VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT |
                        VK_ACCESS_TRANSFER_WRITE_BIT,
                    VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_EARLY_FRAGMENT_TESTS_BIT |
                        VK_PIPELINE_STAGE_LATE_FRAGMENT_TESTS_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                        VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_READ_BIT | VK_ACCESS_DEPTH_STENCIL_ATTACHMENT_WRITE_BIT)
      // Out: the next frame's blending, a readback copy or a presenter's shader read.
      .dependencyOut(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                     VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT |
                         VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT,
                     VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT |
                         VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_SHADER_READ_BIT)
      .build(ctx);
}

enum class Kind { Depth, Shade, Background };

VkPipeline makePipeline(const VulkanContext& ctx, const Layouts& l, Kind kind, bool doubleSided, VkShaderModule vert,
                        VkShaderModule frag, uint32_t method = 0, bool normalMapped = false, bool tint = false,
                        bool uv1 = false, uint32_t background = DE_BACKGROUND_SHARP, uint32_t view = DE_VIEW_SHADED) {
  GraphicsPipelineDesc d;
  d.layout = l.pipeline;
  d.renderPass = l.loadPass;  // compatible with clearPass
  d.vertex = vert;
  d.fragment = kind == Kind::Depth ? VK_NULL_HANDLE : frag;  // the prepass writes depth only
  // shade.frag's specialisation constants (DE_SPEC_*): the estimator, normal map, tint, second UV set, view.
  const uint32_t values[5] = {method, normalMapped ? VK_TRUE : VK_FALSE, tint ? VK_TRUE : VK_FALSE,
                              uv1 ? VK_TRUE : VK_FALSE, view};
  const VkSpecializationMapEntry entries[5] = {{DE_SPEC_METHOD, 0, 4},
                                               {DE_SPEC_NORMAL_MAP, 4, 4},
                                               {DE_SPEC_TINT, 8, 4},
                                               {DE_SPEC_UV1, 12, 4},
                                               {DE_SPEC_VIEW, 16, 4}};
  VkSpecializationInfo spec{5, entries, sizeof(values), values};
  // background.frag's: the estimator and DE_BACKGROUND_*.
  const uint32_t backgroundValues[2] = {method, background};
  const VkSpecializationMapEntry backgroundEntries[2] = {{DE_SPEC_METHOD, 0, 4}, {DE_SPEC_BACKGROUND_BLUR, 4, 4}};
  VkSpecializationInfo backgroundSpec{2, backgroundEntries, sizeof(backgroundValues), backgroundValues};
  if (kind == Kind::Shade) d.fragmentConstants = &spec;
  if (kind == Kind::Background) d.fragmentConstants = &backgroundSpec;
  if (kind != Kind::Background) {
    VertexInput input = sceneVertexInput(normalMapped, uv1);
    d.vertexBindings = std::move(input.bindings);
    d.vertexAttributes = std::move(input.attributes);
  }
  d.cullMode = (kind == Kind::Background || doubleSided) ? VK_CULL_MODE_NONE : VK_CULL_MODE_BACK_BIT;
  d.frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  d.depthTest = true;
  d.depthWrite = kind == Kind::Depth;
  d.depthCompare = kind == Kind::Depth ? VK_COMPARE_OP_LESS : VK_COMPARE_OP_EQUAL;
  // Running mean: dst = src * w + dst * (1 - w) with w = 1 / (k + 1) in the blend constants.
  VkPipelineColorBlendAttachmentState& blend = d.blend;
  blend.blendEnable = kind == Kind::Depth ? VK_FALSE : VK_TRUE;
  blend.srcColorBlendFactor = blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_CONSTANT_ALPHA;
  blend.dstColorBlendFactor = blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA;
  blend.colorBlendOp = blend.alphaBlendOp = VK_BLEND_OP_ADD;
  blend.colorWriteMask = kind == Kind::Depth ? 0u : 0xFu;
  d.dynamicBlendConstants = true;
  return createGraphicsPipeline(ctx, d);
}

}  // namespace

ShaderSet embeddedShaders() {
  return {words(spv_scene_vert), words(spv_shade_frag), words(spv_background_vert), words(spv_background_frag)};
}

DescriptorLayoutBuilder frameSetBindings() {
  const VkShaderStageFlags all =
      VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT | VK_SHADER_STAGE_COMPUTE_BIT;
  return DescriptorLayoutBuilder{}
      .add(DE_BINDING_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, all)
      .add(DE_BINDING_ENV, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, all)
      .add(DE_BINDING_PYRAMID, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, all)
      .add(DE_BINDING_PYRAMID_RECTS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, all);
}

DescriptorLayoutBuilder materialSetBindings() {
  const VkShaderStageFlags frag = VK_SHADER_STAGE_FRAGMENT_BIT;
  return DescriptorLayoutBuilder{}
      .add(DE_BINDING_ROUGHNESS_TEX, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, frag)
      .add(DE_BINDING_MATERIAL, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, frag)
      .add(DE_BINDING_NORMAL_TEX, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, frag)
      .add(DE_BINDING_BASECOLOR_TEX, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, frag);
}

Layouts createLayouts(const VulkanContext& ctx) {
  Layouts l;
  OnFailure undo{[&] { destroyLayouts(ctx, l); }};
  l.frame = frameSetBindings().build(ctx);
  l.material = materialSetBindings().build(ctx);
  VkDescriptorSetLayout sets[2] = {l.frame, l.material};
  VkPushConstantRange push{VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(gpu::DrawParams)};
  l.pipeline = createPipelineLayout(ctx, sets, 2, push);
  l.clearPass = makeRenderPass(ctx, true);
  l.loadPass = makeRenderPass(ctx, false);
  return l;
}

void destroyLayouts(const VulkanContext& ctx, Layouts& l) {
  if (l.clearPass) vkDestroyRenderPass(ctx.device, l.clearPass, nullptr);
  if (l.loadPass) vkDestroyRenderPass(ctx.device, l.loadPass, nullptr);
  if (l.pipeline) vkDestroyPipelineLayout(ctx.device, l.pipeline, nullptr);
  if (l.frame) vkDestroyDescriptorSetLayout(ctx.device, l.frame, nullptr);
  if (l.material) vkDestroyDescriptorSetLayout(ctx.device, l.material, nullptr);
  l = Layouts{};
}

Pipelines createPipelines(const VulkanContext& ctx, const Layouts& layouts, const ShaderSet& shaders) {
  Pipelines p;
  OnFailure undo{[&] { destroyPipelines(ctx, p); }};
  // The modules stay for the variants built on first use.
  p.sceneVert = createShaderModule(ctx, shaders.sceneVert.data(), shaders.sceneVert.size() * 4);
  p.shadeFrag = createShaderModule(ctx, shaders.shadeFrag.data(), shaders.shadeFrag.size() * 4);
  p.backgroundVert = createShaderModule(ctx, shaders.backgroundVert.data(), shaders.backgroundVert.size() * 4);
  p.backgroundFrag = createShaderModule(ctx, shaders.backgroundFrag.data(), shaders.backgroundFrag.size() * 4);
  for (int s = 0; s < 2; ++s) {
    depthPipeline(ctx, layouts, p, false, s == 1);
    for (uint32_t m = 0; m < DE_SHADE_PIPELINES; ++m) shadePipeline(ctx, layouts, p, m, false, false, false, s == 1);
  }
  p.background = makePipeline(ctx, layouts, Kind::Background, false, p.backgroundVert, p.backgroundFrag);
  return p;
}

VkPipeline blurredBackgroundPipeline(const VulkanContext& ctx, const Layouts& layouts, Pipelines& p, uint32_t method,
                                     bool oneLevel) {
  method = oneLevel ? DE_METHOD_PREFILTERED : std::min(method, DE_SHADE_PIPELINES - 1);
  VkPipeline& slot = p.blurredBackground[oneLevel ? DE_SHADE_PIPELINES : method];
  if (!slot)
    slot = makePipeline(ctx, layouts, Kind::Background, false, p.backgroundVert, p.backgroundFrag, method, false, false,
                        false, oneLevel ? DE_BACKGROUND_ONE_LEVEL : DE_BACKGROUND_BLURRED);
  return slot;
}

VkPipeline shadePipeline(const VulkanContext& ctx, const Layouts& layouts, Pipelines& p, uint32_t method,
                         bool normalMapped, bool tint, bool uv1, bool doubleSided, uint32_t view) {
  if (view != DE_VIEW_SHADED && view < DE_VIEW_COUNT) {
    VkPipeline& slot = p.view[view][(normalMapped ? 1 : 0) | (uv1 ? 4 : 0)][doubleSided ? 1 : 0];
    if (!slot)
      slot = makePipeline(ctx, layouts, Kind::Shade, doubleSided, p.sceneVert, p.shadeFrag, DE_METHOD_PAPER,
                          normalMapped, false, uv1, DE_BACKGROUND_SHARP, view);
    return slot;
  }
  method = std::min(method, DE_SHADE_PIPELINES - 1);
  VkPipeline& slot = p.shade[method][(normalMapped ? 1 : 0) | (tint ? 2 : 0) | (uv1 ? 4 : 0)][doubleSided ? 1 : 0];
  if (!slot)
    slot =
        makePipeline(ctx, layouts, Kind::Shade, doubleSided, p.sceneVert, p.shadeFrag, method, normalMapped, tint, uv1);
  return slot;
}

VkPipeline depthPipeline(const VulkanContext& ctx, const Layouts& layouts, Pipelines& p, bool normalMapped,
                         bool doubleSided) {
  VkPipeline& slot = p.depth[normalMapped ? 1 : 0][doubleSided ? 1 : 0];
  if (!slot)
    slot = makePipeline(ctx, layouts, Kind::Depth, doubleSided, p.sceneVert, p.shadeFrag, 0, normalMapped, false);
  return slot;
}

void destroyPipelines(const VulkanContext& ctx, Pipelines& p) {
  if (p.background) vkDestroyPipeline(ctx.device, p.background, nullptr);
  for (VkPipeline x : p.blurredBackground)
    if (x) vkDestroyPipeline(ctx.device, x, nullptr);
  for (auto& nm : p.depth)
    for (VkPipeline x : nm)
      if (x) vkDestroyPipeline(ctx.device, x, nullptr);
  for (auto& method : p.shade)
    for (auto& variant : method)
      for (VkPipeline x : variant)
        if (x) vkDestroyPipeline(ctx.device, x, nullptr);
  for (auto& view : p.view)
    for (auto& variant : view)
      for (VkPipeline x : variant)
        if (x) vkDestroyPipeline(ctx.device, x, nullptr);
  for (VkShaderModule m : {p.sceneVert, p.shadeFrag, p.backgroundVert, p.backgroundFrag})
    if (m) vkDestroyShaderModule(ctx.device, m, nullptr);
  p = Pipelines{};
}

}  // namespace diffenv
