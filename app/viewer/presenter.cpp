// presenter.cpp — present render pass, tone-map pipeline, per-frame sync and the acquire/submit/present cycle.
#include "app/viewer/presenter.h"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "present.frag.h"
#include "present.vert.h"
#include "renderer/gpu/pipelines.h"
#include "renderer/vk/check.h"
#include "renderer/vk/lifetime.h"
#include "renderer/vk/pipeline.h"

namespace diffenv {

namespace {

struct PresentPush {
  float display[4];  // x: exposure scale
  uint32_t mode[4];  // x: tone map, y: encode sRGB, zw: output size
};

VkRenderPass makePass(const VulkanContext& ctx, VkFormat format) {
  VkAttachmentDescription att{};
  att.format = format;
  att.samples = VK_SAMPLE_COUNT_1_BIT;
  att.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  att.storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  att.stencilLoadOp = VK_ATTACHMENT_LOAD_OP_DONT_CARE;
  att.stencilStoreOp = VK_ATTACHMENT_STORE_OP_DONT_CARE;
  att.initialLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  att.finalLayout = VK_IMAGE_LAYOUT_PRESENT_SRC_KHR;
  VkAttachmentReference ref{0, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL};
  VkSubpassDescription sub{};
  sub.pipelineBindPoint = VK_PIPELINE_BIND_POINT_GRAPHICS;
  sub.colorAttachmentCount = 1;
  sub.pColorAttachments = &ref;
  // The acquire semaphore is waited at COLOR_ATTACHMENT_OUTPUT; the layout transition follows it.
  VkSubpassDependency dep{};
  dep.srcSubpass = VK_SUBPASS_EXTERNAL;
  dep.dstSubpass = 0;
  dep.srcStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.dstStageMask = VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT;
  dep.srcAccessMask = 0;
  dep.dstAccessMask = VK_ACCESS_COLOR_ATTACHMENT_READ_BIT | VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT;
  VkRenderPassCreateInfo ci{VK_STRUCTURE_TYPE_RENDER_PASS_CREATE_INFO};
  ci.attachmentCount = 1;
  ci.pAttachments = &att;
  ci.subpassCount = 1;
  ci.pSubpasses = &sub;
  ci.dependencyCount = 1;
  ci.pDependencies = &dep;
  VkRenderPass pass;
  VK_CHECK(vkCreateRenderPass(ctx.device, &ci, nullptr, &pass));
  return pass;
}

void destroyPipelines(const VulkanContext& ctx, VkPipeline (&pipes)[DE_TONEMAP_COUNT]) {
  for (VkPipeline& pipe : pipes) {
    if (pipe) vkDestroyPipeline(ctx.device, pipe, nullptr);
    pipe = VK_NULL_HANDLE;
  }
}

// One pipeline per tone curve (present.frag's constant_id 0), so each pixel runs only its own curve.
void makePipelines(const VulkanContext& ctx, const Presenter& p, const PresentShaders& shaders,
                   VkPipeline (&out)[DE_TONEMAP_COUNT]) {
  const ShaderModule vert = shaderModule(ctx, shaders.vert), frag = shaderModule(ctx, shaders.frag);
  OnFailure undo{[&] { destroyPipelines(ctx, out); }};
  for (uint32_t tonemap = 0; tonemap < DE_TONEMAP_COUNT; ++tonemap) {
    VkSpecializationMapEntry entry{0, 0, sizeof(uint32_t)};
    VkSpecializationInfo spec{1, &entry, sizeof(uint32_t), &tonemap};
    GraphicsPipelineDesc d;  // a full-screen triangle from the vertex index, no depth, no blending
    d.layout = p.layout;
    d.renderPass = p.pass;
    d.vertex = *vert;
    d.fragment = *frag;
    d.fragmentConstants = &spec;
    out[tonemap] = createGraphicsPipeline(ctx, d);
  }
}

void makeFramebuffers(const VulkanContext& ctx, Presenter& p) {
  for (VkImageView view : p.swapchain.views) {
    VkFramebufferCreateInfo fi{VK_STRUCTURE_TYPE_FRAMEBUFFER_CREATE_INFO};
    fi.renderPass = p.pass;
    fi.attachmentCount = 1;
    fi.pAttachments = &view;
    fi.width = p.swapchain.extent.width;
    fi.height = p.swapchain.extent.height;
    fi.layers = 1;
    VkFramebuffer fb;
    VK_CHECK(vkCreateFramebuffer(ctx.device, &fi, nullptr, &fb));
    p.framebuffers.push_back(fb);
  }
}

void destroyFramebuffers(const VulkanContext& ctx, Presenter& p) {
  for (VkFramebuffer fb : p.framebuffers) vkDestroyFramebuffer(ctx.device, fb, nullptr);
  p.framebuffers.clear();
}

void makeDescriptors(const VulkanContext& ctx, Presenter& p) {
  VkDescriptorSetLayoutBinding b{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1, VK_SHADER_STAGE_FRAGMENT_BIT,
                                 nullptr};
  VkDescriptorSetLayoutCreateInfo li{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  li.bindingCount = 1;
  li.pBindings = &b;
  VK_CHECK(vkCreateDescriptorSetLayout(ctx.device, &li, nullptr, &p.setLayout));
  VkPushConstantRange push{VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(PresentPush)};
  p.layout = createPipelineLayout(ctx, &p.setLayout, 1, push);
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 1};
  p.pool = createDescriptorPool(ctx, 1, &size, 1);
  allocateDescriptorSets(ctx, p.pool, p.setLayout, 1, &p.set);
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
  makeFramebuffers(ctx, p);
  makeDescriptors(ctx, p);
  makePipelines(ctx, p, embeddedPresentShaders(), p.pipelines);
  p.frame = createCommandSlot(ctx, true);  // signalled: the first waitFrame returns at once
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  VK_CHECK(vkCreateSemaphore(ctx.device, &si, nullptr, &p.imageReady));
  return p;
}

void destroyPresenter(const VulkanContext& ctx, Presenter& p) {
  if (!ctx.device) return;
  vkDeviceWaitIdle(ctx.device);
  if (p.imageReady) vkDestroySemaphore(ctx.device, p.imageReady, nullptr);
  destroyCommandSlot(ctx, p.frame);
  destroyPipelines(ctx, p.pipelines);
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
  VkPipeline next[DE_TONEMAP_COUNT] = {};
  makePipelines(ctx, p, shaders, next);
  {
    OnFailure undo{[&] { destroyPipelines(ctx, next); }};
    VK_CHECK(vkDeviceWaitIdle(ctx.device));
  }
  destroyPipelines(ctx, p.pipelines);
  for (uint32_t i = 0; i < DE_TONEMAP_COUNT; ++i) p.pipelines[i] = next[i];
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
  VkDescriptorImageInfo info{p.sampler, target.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  VkWriteDescriptorSet w{VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
  w.dstSet = p.set;
  w.dstBinding = 0;
  w.descriptorCount = 1;
  w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w.pImageInfo = &info;
  vkUpdateDescriptorSets(ctx.device, 1, &w, 0, nullptr);
  imageBarrier(cmd, target.image, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
               VK_PIPELINE_STAGE_COLOR_ATTACHMENT_OUTPUT_BIT, VK_ACCESS_COLOR_ATTACHMENT_WRITE_BIT,
               VK_PIPELINE_STAGE_FRAGMENT_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  const VkExtent2D ext = p.swapchain.extent;
  VkClearValue clear{};
  VkRenderPassBeginInfo bi{VK_STRUCTURE_TYPE_RENDER_PASS_BEGIN_INFO};
  bi.renderPass = p.pass;
  bi.framebuffer = p.framebuffers[image];
  bi.renderArea = {{0, 0}, ext};
  bi.clearValueCount = 1;
  bi.pClearValues = &clear;
  vkCmdBeginRenderPass(cmd, &bi, VK_SUBPASS_CONTENTS_INLINE);
  VkViewport vp{0.0f, 0.0f, float(ext.width), float(ext.height), 0.0f, 1.0f};
  VkRect2D sc{{0, 0}, ext};
  vkCmdSetViewport(cmd, 0, 1, &vp);
  vkCmdSetScissor(cmd, 0, 1, &sc);
  vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.pipelines[std::min(display.tonemap, DE_TONEMAP_COUNT - 1)]);
  vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_GRAPHICS, p.layout, 0, 1, &p.set, 0, nullptr);
  PresentPush push{{float(std::exp2(double(display.exposureEv))), 0, 0, 0},
                   {display.tonemap, p.swapchain.srgbFormat ? 0u : 1u, ext.width, ext.height}};
  vkCmdPushConstants(cmd, p.layout, VK_SHADER_STAGE_FRAGMENT_BIT, 0, sizeof(push), &push);
  vkCmdDraw(cmd, 3, 1, 0, 0);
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
