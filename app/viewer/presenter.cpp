// presenter.cpp — present render pass, tone-map pipeline, per-frame sync and the acquire/submit/present cycle.
#include "app/viewer/presenter.h"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "present.frag.h"
#include "present.vert.h"
#include "renderer/gpu/pipelines.h"
#include "renderer/vk/check.h"
#include "renderer/vk/descriptors.h"
#include "renderer/vk/lifetime.h"
#include "renderer/vk/pipeline.h"
#include "renderer/vk/render_pass.h"
#include "shading_params.h"

namespace diffenv {

namespace {

// The preview's display image: like the swapchain, encoded (UNORM: the shader encodes, the stretch
// filters encoded values) or sRGB (the format encodes and decodes). Both are required colour
// attachments with linear filtering.
VkFormat displayFormat(const Presenter& p) {
  return p.swapchain.srgbFormat ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
}

// The swapchain's pass: written whole by the full-screen triangle (no load, no clear), then presented.
// The acquire semaphore is waited at COLOR_ATTACHMENT_OUTPUT; the layout transition follows it.
VkRenderPass makePass(const VulkanContext& ctx, VkFormat format) {
  return RenderPassBuilder{}
      .color(format, VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_PRESENT_SRC_KHR)
      .dependencyIn(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, 0, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT)
      .build(ctx);
}

// The display pass: written whole (no load), then read by the swapchain pass's fragment shader.
VkRenderPass makeDisplayPass(const VulkanContext& ctx, VkFormat format) {
  return RenderPassBuilder{}
      .color(format, VK_ATTACHMENT_LOAD_OP_DONT_CARE, VK_IMAGE_LAYOUT_UNDEFINED,
             VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL)
      // The last frame's read, before this write; this write, before the swapchain pass samples it.
      .dependencyIn(VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
                    VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT)
      .dependencyOut(VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
                     VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT)
      .build(ctx);
}

// Direct: the target at the swapchain's size, tone-mapped into it. ToDisplay: tone-mapped at its own
// size into p.display. FromDisplay: p.display stretched into the swapchain.
enum class PresentKind : uint32_t { Direct, ToDisplay, FromDisplay, Count };

size_t variantIndex(PresentKind kind, uint32_t tonemap) {
  if (kind == PresentKind::FromDisplay) tonemap = 0;  // already tone-mapped
  return size_t(kind) * DE_TONEMAP_COUNT + std::min(tonemap, DE_TONEMAP_COUNT - 1);
}

VkPipeline makePipeline(const VulkanContext& ctx, const Presenter& p, const PresentShaders& shaders, PresentKind kind,
                        uint32_t tonemap) {
  const ShaderModule vert = shaderModule(ctx, shaders.vert), frag = shaderModule(ctx, shaders.frag);
  const bool from = kind == PresentKind::FromDisplay, to = kind == PresentKind::ToDisplay;
  const uint32_t values[4] = {from ? 1u : 0u, from || p.swapchain.srgbFormat ? 0u : 1u,
                              std::min(tonemap, DE_TONEMAP_COUNT - 1), from ? 1u : 0u};
  const VkSpecializationMapEntry entries[4] = {{DE_PRESENT_SPEC_STRETCH, 0, 4},
                                               {DE_PRESENT_SPEC_ENCODE_SRGB, 4, 4},
                                               {DE_PRESENT_SPEC_TONEMAP, 8, 4},
                                               {DE_PRESENT_SPEC_STRETCH_DISPLAY, 12, 4}};
  const VkSpecializationInfo spec{4, entries, sizeof(values), values};
  GraphicsPipelineDesc d;  // a full-screen triangle from the vertex index, no depth, no blending
  d.layout = p.layout;
  d.renderPass = to ? p.displayPass : p.pass;
  d.vertex = *vert;
  d.fragment = *frag;
  d.fragmentConstants = &spec;
  return createGraphicsPipeline(ctx, d);
}

void destroyVariants(const VulkanContext& ctx, Presenter& p) {
  for (VkPipeline& v : p.variants)
    if (v) vkDestroyPipeline(ctx.device, v, nullptr);
  p.variants.assign(size_t(PresentKind::Count) * DE_TONEMAP_COUNT, VK_NULL_HANDLE);
}

VkPipeline variant(const VulkanContext& ctx, Presenter& p, PresentKind kind, uint32_t tonemap) {
  VkPipeline& v = p.variants[variantIndex(kind, tonemap)];
  if (!v) v = makePipeline(ctx, p, p.shaders, kind, tonemap);
  return v;
}

void destroyDisplayImage(const VulkanContext& ctx, Presenter& p) {
  if (p.displayFramebuffer) vkDestroyFramebuffer(ctx.device, p.displayFramebuffer, nullptr);
  p.displayFramebuffer = VK_NULL_HANDLE;
  destroyImage(ctx, p.display);
}

// After waitFrame (nothing in flight uses the old one): p.display at the target's size.
void ensureDisplayImage(const VulkanContext& ctx, Presenter& p, uint32_t width, uint32_t height) {
  if (p.display.image && p.display.width == width && p.display.height == height) return;
  destroyDisplayImage(ctx, p);
  p.display = createImage(ctx, ImageDesc{displayFormat(p), width, height, 1, 1,
                                         VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT});
  p.displayFramebuffer = createFramebuffer(ctx, p.displayPass, {p.display.view}, {width, height});
}

void writeImageDescriptor(const VulkanContext& ctx, VkDescriptorSet set, VkSampler sampler, VkImageView view) {
  DescriptorWriter{}.sampledImage(DE_BINDING_PRESENT_TARGET, sampler, view).update(ctx, set);
}

// A full-screen triangle over `extent` in the pass begun last.
void drawFullScreen(VkCommandBuffer cmd, const Presenter& p, VkPipeline pipe, VkDescriptorSet set, VkExtent2D extent,
                    const DisplaySettings& display) {
  VkViewport vp{0.0f, 0.0f, float(extent.width), float(extent.height), 0.0f, 1.0f};
  VkRect2D sc{{0, 0}, extent};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, pipe);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.layout, 0, 1, &set, 0, nullptr);
  gpu::PresentParams push{{float(std::exp2(double(display.exposureEv))), 0, 0, 0},
                          {display.tonemap, p.swapchain.srgbFormat ? 0u : 1u, extent.width, extent.height}};
  vkCmdPushConstants(cmd, p.layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
  vkCmdDraw(cmd, 3, 1, 0, 0);
}

void makeFramebuffers(const VulkanContext& ctx, Presenter& p) {
  for (VkImageView view : p.swapchain.views)
    p.framebuffers.push_back(createFramebuffer(ctx, p.pass, {view}, p.swapchain.extent));
}

void destroyFramebuffers(const VulkanContext& ctx, Presenter& p) {
  for (VkFramebuffer fb : p.framebuffers) vkDestroyFramebuffer(ctx.device, fb, nullptr);
  p.framebuffers.clear();
}

// Two sets of present.frag's one binding: the renderer's target and the preview's display image.
void makeDescriptors(const VulkanContext& ctx, Presenter& p) {
  DescriptorLayoutBuilder bindings;
  bindings.add(DE_BINDING_PRESENT_TARGET, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, VK_SHADER_STAGE_FRAGMENT_BIT);
  p.setLayout = bindings.build(ctx);
  VkPushConstantRange push{VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(gpu::PresentParams)};
  p.layout = createPipelineLayout(ctx, &p.setLayout, 1, push);
  p.pool = createDescriptorPool(ctx, bindings, 2);
  VkDescriptorSet sets[2];
  allocateDescriptorSets(ctx, p.pool, p.setLayout, 2, sets);
  p.set = sets[0];
  p.displaySet = sets[1];
  // Bilinear only matters for the preview stretch; RGBA32F linear filtering is optional on some GPUs.
  SamplerDesc sd;
  sd.filter = formatSupports(ctx, kColorFormat, VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT) ? VK_FILTER_LINEAR
                                                                                                   : VK_FILTER_NEAREST;
  sd.mipmap = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sd.u = sd.v = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sd.maxLod = 0.0f;
  p.sampler = createSampler(ctx, sd);
}

void imageBarrier(VkCommandBuffer cmd, VkImage image, VkImageLayout from, VkImageLayout to,
                  VkPipelineStageFlags srcStage, VkAccessFlags srcAccess, VkPipelineStageFlags dstStage,
                  VkAccessFlags dstAccess) {
  VkImageMemoryBarrier b{VK_STRUCTURE_TYPE_IMAGE_MEMORY_BARRIER};
  b.srcAccessMask = srcAccess;
  b.dstAccessMask = dstAccess;
  b.oldLayout = from;
  b.newLayout = to;
  b.srcQueueFamilyIndex = b.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
  b.image = image;
  b.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  vkCmdPipelineBarrier(cmd, srcStage, dstStage, 0, 0, nullptr, 0, nullptr, 1, &b);
}

}  // namespace

PresentShaders embeddedPresentShaders() {
  return {std::vector<uint32_t>(std::begin(spv_present_vert), std::end(spv_present_vert)),
          std::vector<uint32_t>(std::begin(spv_present_frag), std::end(spv_present_frag))};
}

Presenter createPresenter(const VulkanContext& ctx, VkSurfaceKHR surface, PresentPreference pref,
                          VkExtent2D framebuffer) {
  Presenter p;
  OnFailure undo{[&] { destroyPresenter(ctx, p); }};
  p.surface = surface;
  p.preference = pref;
  VkBool32 supported = VK_FALSE;
  VK_CHECK(vkGetPhysicalDeviceSurfaceSupportKHR(ctx.physicalDevice, ctx.queueFamily, surface, &supported));
  if (!supported)
    throw VulkanError(std::string(ctx.properties.deviceName) + " cannot present to this window (try --device)",
                      VK_ERROR_INCOMPATIBLE_DISPLAY_KHR);
  VkSurfaceFormatKHR format = chooseSurfaceFormat(ctx, surface);
  p.swapchain = createSwapchain(ctx, surface, format, pref, framebuffer, VK_NULL_HANDLE);
  p.pass = makePass(ctx, format.format);
  p.displayPass = makeDisplayPass(ctx, displayFormat(p));
  makeFramebuffers(ctx, p);
  makeDescriptors(ctx, p);
  p.shaders = embeddedPresentShaders();
  destroyVariants(ctx, p);
  variant(ctx, p, PresentKind::Direct, DE_TONEMAP_ACES);  // the usual one now; a bad shader fails here
  p.frame = createCommandSlot(ctx, true);                 // signalled: the first waitFrame returns at once
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VK_CHECK(vkCreateSemaphore(ctx.device, &si, nullptr, &p.imageReady));
  return p;
}

void destroyPresenter(const VulkanContext& ctx, Presenter& p) {
  if (!ctx.device) return;
  vkDeviceWaitIdle(ctx.device);
  if (p.imageReady) vkDestroySemaphore(ctx.device, p.imageReady, nullptr);
  destroyCommandSlot(ctx, p.frame);
  destroyVariants(ctx, p);
  destroyDisplayImage(ctx, p);
  if (p.displayPass) vkDestroyRenderPass(ctx.device, p.displayPass, nullptr);
  if (p.sampler) vkDestroySampler(ctx.device, p.sampler, nullptr);
  if (p.pool) vkDestroyDescriptorPool(ctx.device, p.pool, nullptr);
  if (p.layout) vkDestroyPipelineLayout(ctx.device, p.layout, nullptr);
  if (p.setLayout) vkDestroyDescriptorSetLayout(ctx.device, p.setLayout, nullptr);
  destroyFramebuffers(ctx, p);
  if (p.pass) vkDestroyRenderPass(ctx.device, p.pass, nullptr);
  destroySwapchain(ctx, p.swapchain);
  p = Presenter{};
}

bool recreateSwapchain(const VulkanContext& ctx, Presenter& p, VkExtent2D framebuffer) {
  VK_CHECK(vkDeviceWaitIdle(ctx.device));
  VkExtent2D now = currentSurfaceExtent(ctx, p.surface, framebuffer);
  if (now.width == 0 || now.height == 0) return false;  // minimised meanwhile: keep the old one, stay stale
  destroyFramebuffers(ctx, p);
  Swapchain next = createSwapchain(ctx, p.surface, p.swapchain.format, p.preference, framebuffer, p.swapchain.handle);
  destroySwapchain(ctx, p.swapchain);
  p.swapchain = next;
  makeFramebuffers(ctx, p);
  p.stale = false;
  return true;
}

void replacePresentShaders(const VulkanContext& ctx, Presenter& p, const PresentShaders& shaders) {
  VkPipeline next = makePipeline(ctx, p, shaders, PresentKind::Direct, DE_TONEMAP_ACES);  // throws: old ones stay
  VK_CHECK(vkDeviceWaitIdle(ctx.device));
  destroyVariants(ctx, p);
  p.shaders = shaders;
  p.variants[variantIndex(PresentKind::Direct, DE_TONEMAP_ACES)] = next;
}

void waitFrame(const VulkanContext& ctx, Presenter& p) {
  VK_CHECK(vkWaitForFences(ctx.device, 1, &p.frame.fence, VK_TRUE, UINT64_MAX));
}

bool acquireImage(const VulkanContext& ctx, Presenter& p, uint32_t& image) {
  VkResult r = vkAcquireNextImageKHR(ctx.device, p.swapchain.handle, UINT64_MAX, p.imageReady, VK_NULL_HANDLE, &image);
  if (r == VK_ERROR_OUT_OF_DATE_KHR) {
    p.stale = true;
    return false;
  }
  if (r == VK_SUBOPTIMAL_KHR) p.stale = true;  // the semaphore is signalled: draw and present this one
  else VK_CHECK(r);
  return true;
}

VkCommandBuffer beginFrameCommands(const VulkanContext& ctx, Presenter& p) {
  VK_CHECK(vkResetFences(ctx.device, 1, &p.frame.fence));
  return beginCommands(p.frame);
}

void recordPresentPass(const VulkanContext& ctx, Presenter& p, const Image& target, uint32_t image,
                       const DisplaySettings& display, const std::function<void(VkCommandBuffer)>& overlay) {
  VkCommandBuffer cmd = p.frame.cmd;
  // Written every frame (the previous one is done: waitFrame): a resized target may even reuse the
  // old view's handle value, so comparing handles would not be enough.
  writeImageDescriptor(ctx, p.set, p.sampler, target.view);
  imageBarrier(cmd, target.image, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
               VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
               VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  const VkExtent2D ext = p.swapchain.extent;
  const bool stretch = target.width != ext.width || target.height != ext.height;
  VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  if (stretch) {  // tone map at the target's size first
    ensureDisplayImage(ctx, p, target.width, target.height);
    writeImageDescriptor(ctx, p.displaySet, p.sampler, p.display.view);
    bi.renderPass = p.displayPass;
    bi.framebuffer = p.displayFramebuffer;
    bi.renderArea = {{0, 0}, {target.width, target.height}};
    vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
    drawFullScreen(cmd, p, variant(ctx, p, PresentKind::ToDisplay, display.tonemap), p.set,
                   {target.width, target.height}, display);
    vkCmdEndRenderPass(cmd);
  }
  bi.renderPass = p.pass;
  bi.framebuffer = p.framebuffers[image];
  bi.renderArea = {{0, 0}, ext};
  vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
  if (stretch) drawFullScreen(cmd, p, variant(ctx, p, PresentKind::FromDisplay, 0), p.displaySet, ext, display);
  else drawFullScreen(cmd, p, variant(ctx, p, PresentKind::Direct, display.tonemap), p.set, ext, display);
  if (overlay) overlay(cmd);
  vkCmdEndRenderPass(cmd);
  imageBarrier(cmd, target.image, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
               VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, 0, VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT,
               VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT);
}

void submitAndPresent(const VulkanContext& ctx, Presenter& p, uint32_t image) {
  VK_CHECK(vkEndCommandBuffer(p.frame.cmd));
  VkPipelineStageFlags waitStage = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.waitSemaphoreCount = 1;
  si.pWaitSemaphores = &p.imageReady;
  si.pWaitDstStageMask = &waitStage;
  si.commandBufferCount = 1;
  si.pCommandBuffers = &p.frame.cmd;
  si.signalSemaphoreCount = 1;
  si.pSignalSemaphores = &p.swapchain.renderDone[image];
  VK_CHECK(vkQueueSubmit(ctx.queue, 1, &si, p.frame.fence));
  VkPresentInfoKHR pi{VK_STRUCTURE_TYPE_PRESENT_INFO_KHR};
  pi.waitSemaphoreCount = 1;
  pi.pWaitSemaphores = &p.swapchain.renderDone[image];
  pi.swapchainCount = 1;
  pi.pSwapchains = &p.swapchain.handle;
  pi.pImageIndices = &image;
  VkResult r = vkQueuePresentKHR(ctx.queue, &pi);
  if (r == VK_ERROR_OUT_OF_DATE_KHR || r == VK_SUBOPTIMAL_KHR) p.stale = true;
  else VK_CHECK(r);
}

}  // namespace diffenv
