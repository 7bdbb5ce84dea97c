// pipelines.h — render passes, descriptor/pipeline layouts and the graphics pipelines of one frame.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"
#include "renderer/vk/descriptors.h"
#include "shading_params.h"

namespace diffenv {

// SPIR-V of every stage; embeddedShaders() gives the ones compiled into the binary at build time.
struct ShaderSet {
  std::vector<uint32_t> sceneVert, shadeFrag, backgroundVert, backgroundFrag;
};
ShaderSet embeddedShaders();

inline constexpr VkFormat kColorFormat = VK_FORMAT_R32G32B32A32_SFLOAT;
inline constexpr VkFormat kDepthFormat = VK_FORMAT_D32_SFLOAT;

struct Layouts {
  VkDescriptorSetLayout frame = VK_NULL_HANDLE;     // set 0: FrameParams, environment, pyramid
  VkDescriptorSetLayout material = VK_NULL_HANDLE;  // set 1: MaterialParams, roughness, normal, base colour textures
  VkPipelineLayout pipeline = VK_NULL_HANDLE;       // + DrawParams push constants
  VkRenderPass clearPass = VK_NULL_HANDLE;          // first frame of a running mean: clears colour
  VkRenderPass loadPass = VK_NULL_HANDLE;           // later frames blend into it
};
Layouts createLayouts(const VulkanContext& ctx);
// The bindings of set 0 and set 1 (DE_BINDING_*): the layouts above and the pools their sets come from.
DescriptorLayoutBuilder frameSetBindings();
DescriptorLayoutBuilder materialSetBindings();
void destroyLayouts(const VulkanContext& ctx, Layouts& l);

// Index [sided]: 0 back faces culled (single-sided materials), 1 no culling (double-sided). Index [nm]: 1 for
// normal-mapped draws, whose tangents come from a vertex stream (0: a zero-stride constant).
// shade[method][variant]: shade.frag with its specialisation constants (DE_SPEC_*) set to the estimator
// DE_METHOD_* (and DE_METHOD_PREFILTERED_CORRECTED, the prefiltered estimator's frames after the first), and
// variant = normal map (bit 0) | tint (bit 1) | second UV set (bit 2: TEXCOORD_1 from a vertex stream at
// binding 2; the depth pipelines read that binding with stride 0, needing no UVs), so the compiler drops the
// code a draw does not use. That matters on lavapipe, which runs both sides of a branch under a lane mask: with the method a
// uniform, every pixel paid for all four estimators (docs/performance.md). Variant 0 and the plain depth
// pipelines are built up front; the others on first use (shadePipeline, depthPipeline).
struct Pipelines {
  VkPipeline depth[2][2] = {};                      // [nm][sided] prepass: depth only, no fragment shader
  VkPipeline shade[DE_SHADE_PIPELINES][8][2] = {};  // [method][variant][sided] EQUAL depth, blended into the mean
  VkPipeline view[DE_VIEW_COUNT][8][2] = {};        // [view][variant][sided]: a debug view (DE_SPEC_VIEW; [0] unused)
  VkPipeline background = VK_NULL_HANDLE;           // far plane, EQUAL depth, blended: the sharp environment
  // The background blurred by the kernel (--background-roughness), per estimator, and [DE_SHADE_PIPELINES]: the
  // prefiltered one in T's own level (DE_BACKGROUND_ONE_LEVEL); built on first use.
  VkPipeline blurredBackground[DE_SHADE_PIPELINES + 1] = {};
  VkShaderModule sceneVert = VK_NULL_HANDLE, shadeFrag = VK_NULL_HANDLE;  // kept for the variants built later
  VkShaderModule backgroundVert = VK_NULL_HANDLE, backgroundFrag = VK_NULL_HANDLE;
};
Pipelines createPipelines(const VulkanContext& ctx, const Layouts& layouts, const ShaderSet& shaders);
void destroyPipelines(const VulkanContext& ctx, Pipelines& p);
// The pipelines of one draw, built on first use (throws VulkanError if that fails).
// view (DE_VIEW_*) other than DE_VIEW_SHADED: that debug view's pipeline (no estimator: method and tint unused).
VkPipeline shadePipeline(const VulkanContext& ctx, const Layouts& layouts, Pipelines& p, uint32_t method,
                         bool normalMapped, bool tint, bool uv1, bool doubleSided, uint32_t view = DE_VIEW_SHADED);
// The blurred background's pipeline for the estimator `method` (DE_METHOD_*; oneLevel: prefiltered with T's own
// level, one lookup), built on first use.
VkPipeline blurredBackgroundPipeline(const VulkanContext& ctx, const Layouts& layouts, Pipelines& p, uint32_t method,
                                     bool oneLevel = false);
VkPipeline depthPipeline(const VulkanContext& ctx, const Layouts& layouts, Pipelines& p, bool normalMapped,
                         bool doubleSided);

}  // namespace diffenv
