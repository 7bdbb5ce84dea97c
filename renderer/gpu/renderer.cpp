// renderer.cpp — target management, frame recording with the depth prepass, timing and readback.
#include "renderer/gpu/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <utility>

#include "renderer/core/shading.h"
#include "renderer/gpu/readback.h"
#include "renderer/vk/check.h"
#include "renderer/vk/descriptors.h"
#include "renderer/vk/lifetime.h"
#include "renderer/vk/render_pass.h"
#include "shading_params.h"

namespace diffenv {

namespace {

void destroyTarget(const VulkanContext& ctx, RenderTarget& t) {
  if (t.framebuffer) vkDestroyFramebuffer(ctx.device, t.framebuffer, nullptr);
  destroyImage(ctx, t.color);
  destroyImage(ctx, t.depth);
  t = RenderTarget{};
}

RenderTarget createTarget(const VulkanContext& ctx, const Layouts& l, uint32_t w, uint32_t h) {
  RenderTarget t;
  t.width = std::max(1u, w);
  t.height = std::max(1u, h);
  OnFailure undo{[&] { destroyTarget(ctx, t); }};
  t.color = createImage(ctx, {kColorFormat, t.width, t.height, 1, 1,
                              VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                  VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT});
  t.depth = createImage(ctx, {kDepthFormat, t.width, t.height, 1, 1, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT,
                              VK_IMAGE_ASPECT_DEPTH_BIT});
  t.framebuffer = createFramebuffer(ctx, l.loadPass, {t.color.view, t.depth.view}, {t.width, t.height});
  return t;
}

Image createConstantImage(const VulkanContext& ctx, VkFormat format, uint32_t layers, const void* texel,
                          size_t texelBytes) {
  Image img =
      createImage(ctx, {format, 1, 1, 1, layers, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT,
                        VK_IMAGE_ASPECT_COLOR_BIT, layers > 1 ? VK_IMAGE_VIEW_TYPE_2D_ARRAY : VK_IMAGE_VIEW_TYPE_2D});
  OnFailure undo{[&] { destroyImage(ctx, img); }};
  StagingBuffers staging{ctx};
  submitNow(ctx, [&](VkCommandBuffer cmd) {
    transitionImage(cmd, img, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
    for (uint32_t l = 0; l < layers; ++l) staging.upload(cmd, img, 0, l, texel, texelBytes);
    transitionImage(cmd, img, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  });
  return img;
}

// Writes the level table the shader reads; the one place where a change of the levels restarts the mean.
void writePyramidParams(Renderer& r) {
  gpu::PyramidParams p = gpuPyramidParams(r.pyramid);
  std::memcpy(r.pyramidUbo.mapped, &p, sizeof(p));
  r.pyramidTable = r.pyramid.tableVersion;
  std::vector<double> levels;
  for (const GpuPyramidLevel& l : r.pyramid.levels)
    if (l.ready) levels.push_back(l.t);
  if (pyramidChangeRestartsMean(r.pyramidShown, r.pyramidLevels, levels)) r.accumulated = 0;
  r.pyramidLevels = std::move(levels);
}

void writeFrameDescriptors(Renderer& r) {
  const bool built = r.pyramid.atlas.view != VK_NULL_HANDLE;
  DescriptorWriter w;
  w.buffer(DE_BINDING_FRAME, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, r.frameUbo.buffer, 0, sizeof(gpu::FrameParams));
  // Until an environment is set, its binding stays unwritten (nothing is drawn before that).
  if (r.env.image.view) w.sampledImage(DE_BINDING_ENV, r.env.sampler, r.env.image.view);
  w.sampledImage(DE_BINDING_PYRAMID, built ? r.pyramid.sampler : r.pyramidSampler,
                 built ? r.pyramid.atlas.view : r.noPyramid.view);
  w.buffer(DE_BINDING_PYRAMID_RECTS, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER, r.pyramidUbo.buffer, 0,
           sizeof(gpu::PyramidParams));
  w.update(*r.ctx, r.frameSet);
  writePyramidParams(r);
}

}  // namespace

Renderer createRenderer(const VulkanContext& ctx, uint32_t width, uint32_t height) {
  Renderer r;
  r.ctx = &ctx;
  OnFailure undo{[&] { destroyRenderer(r); }};
  r.layouts = createLayouts(ctx);
  r.pipelines = createPipelines(ctx, r.layouts, embeddedShaders());
  r.frameUbo = createBuffer(ctx, sizeof(gpu::FrameParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryKind::HostVisible);
  r.pyramidUbo =
      createBuffer(ctx, sizeof(gpu::PyramidParams), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, MemoryKind::HostVisible);
  r.framePool = createDescriptorPool(ctx, frameSetBindings(), 1);
  allocateDescriptorSets(ctx, r.framePool, r.layouts.frame, 1, &r.frameSet);
  uint8_t one = 255;
  r.white = createConstantImage(ctx, VK_FORMAT_R8_UNORM, 1, &one, 1);
  float black[4] = {0, 0, 0, 1};
  r.noPyramid = createConstantImage(ctx, VK_FORMAT_R32G32B32A32_SFLOAT, 1, black, sizeof(black));
  SamplerDesc nearest;
  nearest.filter = VK_FILTER_NEAREST;
  nearest.mipmap = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  r.whiteSampler = createSampler(ctx, nearest);
  r.pyramidSampler = createSampler(ctx, SamplerDesc{});
  r.target = createTarget(ctx, r.layouts, width, height);
  if (ctx.properties.limits.timestampComputeAndGraphics) {
    r.timestampCapacity = 64;
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = 2 * r.timestampCapacity;
    VK_CHECK(vkCreateQueryPool(ctx.device, &qi, nullptr, &r.timestamps));
  }
  writeFrameDescriptors(r);
  return r;
}

void destroyRenderer(Renderer& r) {
  if (!r.ctx) return;
  const VulkanContext& ctx = *r.ctx;
  vkDeviceWaitIdle(ctx.device);
  if (r.timestamps) vkDestroyQueryPool(ctx.device, r.timestamps, nullptr);
  destroyTarget(ctx, r.target);
  destroyGpuScene(ctx, r.scene);
  destroyGpuPyramid(ctx, r.pyramid);
  destroyGpuEnvironment(ctx, r.env);
  destroyBuffer(ctx, r.pyramidUbo);
  if (r.whiteSampler) vkDestroySampler(ctx.device, r.whiteSampler, nullptr);
  if (r.pyramidSampler) vkDestroySampler(ctx.device, r.pyramidSampler, nullptr);
  destroyImage(ctx, r.white);
  destroyImage(ctx, r.noPyramid);
  if (r.framePool) vkDestroyDescriptorPool(ctx.device, r.framePool, nullptr);
  destroyBuffer(ctx, r.frameUbo);
  destroyPipelines(ctx, r.pipelines);
  destroyLayouts(ctx, r.layouts);
  r = Renderer{};
}

namespace {

void resetPyramid(Renderer& r) {
  vkDeviceWaitIdle(r.ctx->device);
  destroyGpuPyramid(*r.ctx, r.pyramid);
  if (r.hostEnv) r.pyramid = createGpuPyramid(*r.ctx, r.hostEnv, r.pyramidQuality);
  r.pyramid.rangeWanted = r.pyramidEveryT;
  r.pyramid.onBackgroundDone = r.pyramidWake;
  writeFrameDescriptors(r);
  r.accumulated = 0;
}

}  // namespace

void setEnvironment(Renderer& r, const Environment& env) {
  GpuEnvironment next = createGpuEnvironment(*r.ctx, env);  // throws before the old one is touched
  std::shared_ptr<const Environment> host;
  {
    OnFailure undo{[&] { destroyGpuEnvironment(*r.ctx, next); }};
    host = std::make_shared<const Environment>(env);  // the CPU pyramid build's source
  }
  vkDeviceWaitIdle(r.ctx->device);
  destroyGpuPyramid(*r.ctx, r.pyramid);
  destroyGpuEnvironment(*r.ctx, r.env);
  r.env = next;
  r.hostEnv = std::move(host);
  resetPyramid(r);
}

void setScene(Renderer& r, const Scene& scene) {
  GpuScene next = createGpuScene(*r.ctx, scene, r.layouts.material, r.white, r.whiteSampler);
  vkDeviceWaitIdle(r.ctx->device);
  destroyGpuScene(*r.ctx, r.scene);
  r.scene = std::move(next);
  r.roughness = summarizeRoughness(scene);
  r.accumulated = 0;
}

void setPyramidQuality(Renderer& r, const PyramidQuality& quality) {
  r.pyramidQuality = quality;
  resetPyramid(r);
}

void resizeTarget(Renderer& r, uint32_t width, uint32_t height) {
  vkDeviceWaitIdle(r.ctx->device);
  destroyTarget(*r.ctx, r.target);
  r.target = createTarget(*r.ctx, r.layouts, width, height);
  r.accumulated = 0;
}

void replaceShaders(Renderer& r, const ShaderSet& shaders) {
  Pipelines next = createPipelines(*r.ctx, r.layouts, shaders);
  vkDeviceWaitIdle(r.ctx->device);
  destroyPipelines(*r.ctx, r.pipelines);
  r.pipelines = next;
  r.accumulated = 0;
}

PyramidNeeds pyramidNeedsFor(const Renderer& r, const ShadingSettings& shading) {
  return pyramidNeeds(r.roughness, shading);
}

void requestPyramid(Renderer& r, const PyramidNeeds& needs) {
  if (r.hostEnv) requestGpuPyramid(r.pyramid, needs);
}

void requestPrefiltered(Renderer& r, const ShadingSettings& shading) {
  requestPyramid(r, pyramidNeedsFor(r, shading));  // the estimator does not change which t are shown
}

void requestEveryRoughness(Renderer& r, bool wanted) {
  r.pyramidEveryT = wanted;
  requestGpuPyramidRange(r.pyramid, wanted);
}

void setPyramidWake(Renderer& r, std::function<void()> wake) {
  r.pyramidWake = std::move(wake);
  r.pyramid.onBackgroundDone = r.pyramidWake;
}

void requestPyramidLevels(Renderer& r, const std::vector<double>& ts) {
  PyramidNeeds n;
  for (double t : ts)
    if (t > 0.0) n.values.push_back(std::min(t, 1.0));
  std::sort(n.values.begin(), n.values.end());
  n.values.erase(std::unique(n.values.begin(), n.values.end()), n.values.end());
  requestPyramid(r, n);
}

bool stepPyramid(Renderer& r, double budgetMs) {
  if (!r.hostEnv) return false;
  if (stepGpuPyramid(*r.ctx, r.pyramid, r.layouts.frame, r.frameSet, budgetMs)) writeFrameDescriptors(r);
  if (r.pyramidTable != r.pyramid.tableVersion) writePyramidParams(r);  // restarts the mean if what is shown reads it
  return gpuPyramidReady(r.pyramid);
}

bool pyramidBusy(const Renderer& r) { return r.hostEnv && gpuPyramidBusy(r.pyramid); }

bool prefilteredCovers(const Renderer& r, const ShadingSettings& shading) {
  return r.hostEnv && gpuPyramidCovers(r.pyramid, pyramidNeedsFor(r, shading));
}

bool prefilteredReady(const Renderer& r) { return r.hostEnv && gpuPyramidReady(r.pyramid); }

bool prefilteredExact(const Renderer& r, const ShadingSettings& shading) {
  return prefilteredReady(r) && r.pyramid.needs == pyramidNeedsFor(r, shading);
}

bool prefilteredErrorEstimate(const Renderer& r, double& rms, double& variance) {
  return prefilteredReady(r) && gpuPyramidErrorEstimate(r.pyramid, rms, variance);
}

double pyramidBuildMs(const Renderer& r) {
  double ms = 0.0;
  for (const PyramidBuildRecord& b : r.pyramid.built)
    if (std::find(r.pyramid.wanted.begin(), r.pyramid.wanted.end(), b.t) != r.pyramid.wanted.end()) ms += b.ms;
  return ms;
}

std::string pyramidReport(const Renderer& r) {
  const GpuPyramid& p = r.pyramid;
  char head[256];
  std::snprintf(head, sizeof head, "pyramid: %zu levels, %ux%u atlas, %.1f MB, built in %.1f ms (%s)", p.wanted.size(),
                p.atlas.width, p.atlas.height, double(gpuPyramidBytes(p)) / 1048576.0, pyramidBuildMs(r),
                describePyramidQuality(p.quality).c_str());
  std::string out = std::string(head) + "\npyramid levels: " + describeGpuPyramid(p);
  if (p.rangeWanted && p.rangeResolved) {
    size_t ready = 0;
    double ms = 0.0;
    for (const GpuPyramidLevel& l : p.levels)
      if (l.ready && std::find(p.range.begin(), p.range.end(), l.t) != p.range.end()) ++ready, ms += l.buildMs;
    char tail[160];
    std::snprintf(tail, sizeof tail, "\npyramid of every t: %zu of %zu levels built in %.0f ms (worker at nice 10)",
                  ready, p.range.size(), ms);
    out += tail;
  }
  return out;
}

namespace {

// The blurred background's lookup pair with prefiltered: T is the same at every pixel, so kernel.glsl's
// pyramidBracket and pyramidWeight are taken once here, on the level table the GPU reads (flags.y: k0 | k1 << 16;
// the weight of k1).
std::pair<uint32_t, float> backgroundLevels(const Renderer& r, float t) {
  const auto* p = static_cast<const gpu::PyramidParams*>(r.pyramidUbo.mapped);
  const uint32_t n = std::min(uint32_t(std::max(p->info.x, 1.0f)), uint32_t(DE_PYRAMID_MAX_LEVELS));
  uint32_t k0 = 0;
  for (uint32_t k = 1; k < n; ++k)
    if (p->level[k].x <= t) k0 = k;
  const uint32_t k1 = std::min(k0 + 1, n - 1);
  const float w = float(shading::pyramidWeight(t, p->level[k0].x, p->level[k1].x));
  return {k0 | (k1 << 16), w};
}

}  // namespace

void updateFrameParams(Renderer& r, const FrameInputs& in) {
  uint32_t method = std::min(in.shading.method, DE_METHOD_COUNT - 1);
  r.askedMethod = method;
  r.view = std::min(in.shading.view, DE_VIEW_COUNT - 1);
  const bool shaded = r.view == DE_VIEW_SHADED;  // a debug view runs no estimator: it needs no pyramid
  r.pyramidExact = false;
  if (method == DE_METHOD_PREFILTERED && shaded) {
    if (r.pyramidFollowsFrames) requestPrefiltered(r, in.shading);
    r.pyramidExact = prefilteredExact(r, in.shading);
    // Not every level built yet: the neighbouring levels if they bracket every t shown, else filtered.
    if (!r.pyramidExact && !gpuPyramidUsable(r.pyramid)) method = DE_METHOD_FILTERED;
  }
  r.method = method;
  r.samples = std::max(1u, in.shading.samples);
  r.normalMaps = in.shading.normalMaps;
  r.tint = in.shading.tint == DE_TINT_BASECOLOR;
  r.blurredBackground = shaded && in.shading.background && in.shading.backgroundRoughness > 0.0f;
  uint32_t split = std::min(r.splitMethod, DE_METHOD_COUNT - 1);
  r.splitExact = false;
  // The split's right side asks for its levels too.
  if (r.splitAt >= 0.0f && split == DE_METHOD_PREFILTERED && shaded) {
    if (r.pyramidFollowsFrames) requestPrefiltered(r, in.shading);
    r.splitExact = prefilteredExact(r, in.shading);
    if (!r.splitExact && !gpuPyramidUsable(r.pyramid)) split = DE_METHOD_FILTERED;
  }
  r.pyramidShown = PyramidReaders{r.view, r.askedMethod, r.splitAt >= 0.0f, r.splitMethod, PyramidNeeds{}};
  if (pyramidReadBy(r.pyramidShown)) r.pyramidShown.needs = pyramidNeedsFor(r, in.shading);  // else none read
  if (method == DE_METHOD_PREFILTERED || split == DE_METHOD_PREFILTERED) {
    r.pyramidFrameWeight = std::max(1.0, gpuPyramidFirstFrameSamples(r.pyramid) / std::max(1u, in.shading.samples));
    if (r.pyramidTable != r.pyramid.tableVersion) writePyramidParams(r);
  }
  r.splitShading = split;
  gpu::FrameParams p{};
  p.viewProj = in.camera.viewProj;
  p.invViewProj = in.camera.invViewProj;
  p.cameraPos = glm::vec4(in.camera.eye, 1.0f);
  p.env = glm::vec4(float(r.env.width), float(r.env.height), float(r.env.levels), in.shading.luminanceClamp);
  const ShadingSettings& s = in.shading;
  p.roughness = glm::vec4(s.checkerA, s.checkerB, s.checkerScale, s.uniformRoughness);
  p.sampling = glm::uvec4(std::max(1u, s.samples), method, s.seed, uint32_t(s.roughnessMode));
  const float tb = std::min(s.backgroundRoughness, 1.0f);
  const auto [levels, weight] = r.blurredBackground ? backgroundLevels(r, tb) : std::pair<uint32_t, float>{0u, 0.0f};
  // Debug views show no background (black, alpha 0): what they show is the model's.
  p.flags = glm::uvec4(s.background && shaded ? DE_FLAG_BACKGROUND : 0u, levels, r.target.width, r.target.height);
  p.envRotation = glm::vec4(glm::vec2(envRotationCosSin(s.envRotationDeg)), tb, weight);
  std::memcpy(r.frameUbo.mapped, &p, sizeof(p));
}

namespace {

// The weight of the upper level of the blurred background's pair (FrameParams.envRotation.w, as written).
float backgroundWeight(const Renderer& r) {
  return static_cast<const gpu::FrameParams*>(r.frameUbo.mapped)->envRotation.w;
}

// The full-screen triangle at the far plane (depth EQUAL 1: where no surface was drawn); frame k for the
// blurred background's samples.
void recordBackground(VkCommandBuffer cmd, const Renderer& r, VkPipeline pipeline, uint32_t k) {
  gpu::DrawParams dp{};
  dp.frame = glm::uvec4(k, 0u, 0u, 0u);
  vkCmdPushConstants(cmd, r.layouts.pipeline, VK_SHADER_STAGE_VERTEX_BIT | VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(dp),
                     &dp);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipeline);
  vkCmdDraw(cmd, 3, 1, 0, 0);
}

}  // namespace

void recordFrame(Renderer& r, VkCommandBuffer cmd, bool restart, uint32_t rowBegin, uint32_t rowEnd) {
  if (restart) r.accumulated = 0;
  const uint32_t k = r.accumulated;
  const uint32_t y0 = std::min(rowBegin, r.target.height - 1), y1 = std::clamp(rowEnd, y0 + 1, r.target.height);
  const bool last = y1 == r.target.height;  // the frame is complete with this band
  VkClearValue clears[2];
  clears[0].color = {{0.0f, 0.0f, 0.0f, 0.0f}};
  clears[1].depthStencil = {1.0f, 0};
  VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  // A restart overwrites every pixel (the model's or the background's, each blended once with weight 1):
  // only a new target, whose contents are undefined, needs its colour cleared (each band of its first
  // frame: the blend would carry a NaN of undefined memory). The clear is a pass over the whole RGBA32F
  // target, some 10 % of a mirror frame on lavapipe.
  bi.renderPass = k == 0 && !r.target.written ? r.layouts.clearPass : r.layouts.loadPass;
  if (last) r.target.written = true;
  bi.framebuffer = r.target.framebuffer;
  const VkRect2D band{{0, int32_t(y0)}, {r.target.width, y1 - y0}};
  bi.renderArea = band;
  bi.clearValueCount = 2;
  bi.pClearValues = clears;
  vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
  VkViewport vp{0.0f, 0.0f, float(r.target.width), float(r.target.height), 0.0f, 1.0f};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &band);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, r.layouts.pipeline, 0, 1, &r.frameSet, 0, nullptr);

  // Depth first, so the expensive shading runs exactly once per pixel and blends exactly once. A draw's
  // pipelines follow its material: normal-mapped (when normal maps are on) or not, tinted or not.
  const VulkanContext& ctx = *r.ctx;
  recordDraws(
      cmd, r.scene, r.layouts.pipeline, r.normalMaps,
      [&](bool nm, bool, bool sided) { return depthPipeline(ctx, r.layouts, r.pipelines, nm, sided); }, false, k);
  // Prefiltered: frame 0 the pyramid's lookup, later frames the corrected estimator; the first frame counts
  // as pyramidFrameWeight of them when its levels are the exact ones. Per side of a split view.
  auto shadeSide = [&](uint32_t method, bool exact) {
    const bool pre = method == DE_METHOD_PREFILTERED;
    const double first = pre && exact ? r.pyramidFrameWeight : 1.0;
    const float w = k == 0 ? 1.0f : float(1.0 / (double(k) + first));
    const float constants[4] = {w, w, w, w};
    vkCmdSetBlendConstants(cmd, constants);
    const uint32_t pipe = pre && k > 0 ? DE_METHOD_PREFILTERED_CORRECTED : method;
    recordDraws(
        cmd, r.scene, r.layouts.pipeline, r.normalMaps,
        [&](bool nm, bool uv1, bool sided) {
          return shadePipeline(ctx, r.layouts, r.pipelines, pipe, nm, r.tint, uv1, sided, r.view);
        },
        true, k);
    // A blurred background is shaded as the model's pixels of this side: the same estimator, samples and
    // frame weight.
    if (r.blurredBackground) {
      // Prefiltered with T's own level built (its weight in the pair is 0): one lookup in it.
      const bool oneLevel = pipe == DE_METHOD_PREFILTERED && backgroundWeight(r) == 0.0f;
      recordBackground(cmd, r, blurredBackgroundPipeline(ctx, r.layouts, r.pipelines, pipe, oneLevel), k);
    }
  };
  const uint32_t splitX =
      r.splitAt < 0.0f ? r.target.width
                       : std::min(r.target.width, uint32_t(std::lround(std::min(r.splitAt, 1.0f) * r.target.width)));
  if (splitX > 0) {
    const VkRect2D left{{0, int32_t(y0)}, {splitX, y1 - y0}};
    vkCmdSetScissor(cmd, 0, 1, &left);
    shadeSide(r.method, r.pyramidExact);
  }
  if (splitX < r.target.width) {  // the split view's right side: the other estimator, same samples
    const VkRect2D right{{int32_t(splitX), int32_t(y0)}, {r.target.width - splitX, y1 - y0}};
    vkCmdSetScissor(cmd, 0, 1, &right);
    shadeSide(r.splitShading, r.splitExact);
  }
  vkCmdSetScissor(cmd, 0, 1, &band);
  if (!r.blurredBackground) {  // the sharp background: weight 1/(k + 1), as a plain estimator's
    const float wb = k == 0 ? 1.0f : float(1.0 / (double(k) + 1.0));
    const float background[4] = {wb, wb, wb, wb};
    vkCmdSetBlendConstants(cmd, background);
    recordBackground(cmd, r, r.pipelines.background, k);
  }
  vkCmdEndRenderPass(cmd);
  if (last) r.accumulated = k + 1;
}

std::vector<double> renderFrames(Renderer& r, const FrameInputs& in, uint32_t frames) {
  const VulkanContext& ctx = *r.ctx;
  updateFrameParams(r, in);
  std::vector<double> times;
  Owned slot{createCommandSlot(ctx), [&ctx](CommandSlot& s) {
               vkDeviceWaitIdle(ctx.device);  // a failed batch may still be on the queue
               destroyCommandSlot(ctx, s);
             }};
  const double period = ctx.properties.limits.timestampPeriod * 1e-6;  // ns -> ms
  bool restart = true;
  for (uint32_t done = 0; done < frames;) {
    // Timestamps bracket each frame; without them a batch is one frame, timed on the CPU.
    uint32_t batch = r.timestamps ? std::min(frames - done, r.timestampCapacity) : 1u;
    VkCommandBuffer cmd = beginCommands(*slot);
    if (r.timestamps) vkCmdResetQueryPool(cmd, r.timestamps, 0, 2 * batch);
    for (uint32_t i = 0; i < batch; ++i) {
      if (r.timestamps) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, r.timestamps, 2 * i);
      recordFrame(r, cmd, restart);
      restart = false;
      if (r.timestamps) vkCmdWriteTimestamp(cmd, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, r.timestamps, 2 * i + 1);
    }
    auto t0 = std::chrono::steady_clock::now();
    submitAndWait(ctx, *slot);
    auto t1 = std::chrono::steady_clock::now();
    if (r.timestamps) {
      std::vector<uint64_t> ts(2 * batch);
      VK_CHECK(vkGetQueryPoolResults(ctx.device, r.timestamps, 0, 2 * batch, ts.size() * 8, ts.data(), 8,
                                     VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
      for (uint32_t i = 0; i < batch; ++i) times.push_back(double(ts[2 * i + 1] - ts[2 * i]) * period);
    } else {
      times.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    done += batch;
  }
  return times;
}

ImageRGBA readbackTarget(Renderer& r) {
  ImageRGBA out;
  out.width = int(r.target.width);
  out.height = int(r.target.height);
  out.rgba = readbackImage(*r.ctx, r.target.color, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {0, 0},
                           {r.target.width, r.target.height});
  return out;
}

}  // namespace diffenv
