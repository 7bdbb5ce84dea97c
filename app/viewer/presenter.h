// presenter.h — shows the renderer's HDR target in the window: tone-map pass into the swapchain, overlay, present.
//
// One frame in flight: waitFrame() before touching anything the previous frame used (the renderer's
// FrameParams buffer, the command buffer, the target's descriptor).
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include <vulkan/vulkan.h>

#include "app/viewer/swapchain.h"
#include "renderer/core/settings.h"
#include "renderer/vk/context.h"
#include "renderer/vk/resources.h"

namespace diffenv {

struct PresentShaders {
  std::vector<uint32_t> vert, frag;
};
PresentShaders embeddedPresentShaders();

struct Presenter {
  VkSurfaceKHR surface = VK_NULL_HANDLE;  // not owned
  PresentPreference preference = PresentPreference::LowLatency;
  Swapchain swapchain;
  VkRenderPass pass = VK_NULL_HANDLE;  // swapchain format; ImGui draws in it too
  std::vector<VkFramebuffer> framebuffers;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  // The present pipelines per specialisation (PresentKind x tone curve; the sRGB encode follows the
  // swapchain), built on first use from `shaders`.
  std::vector<VkPipeline> variants;
  PresentShaders shaders;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;  // the renderer's HDR target
  // A target smaller than the window (the frame budget's preview) is tone-mapped at its own size into
  // `display` (sRGB, 8 bits), which the swapchain pass only stretches: the tone curve runs on the
  // render's pixels, not the window's.
  VkRenderPass displayPass = VK_NULL_HANDLE;
  Image display;
  VkFramebuffer displayFramebuffer = VK_NULL_HANDLE;
  VkDescriptorSet displaySet = VK_NULL_HANDLE;
  VkSampler sampler = VK_NULL_HANDLE;
  CommandSlot frame;  // its fence is signalled when the last submitted frame finished
  VkSemaphore imageReady = VK_NULL_HANDLE;
  bool stale = false;  // OUT_OF_DATE / SUBOPTIMAL seen: recreate before the next frame
};

Presenter createPresenter(const VulkanContext& ctx, VkSurfaceKHR surface, PresentPreference pref,
                          VkExtent2D framebuffer);
void destroyPresenter(const VulkanContext& ctx, Presenter& p);

// Waits for the device, then replaces the swapchain and its framebuffers (same format, same pass).
// False, with nothing changed, when the surface has zero size now (minimised).
bool recreateSwapchain(const VulkanContext& ctx, Presenter& p, VkExtent2D framebuffer);
// Hot reload of present.vert/.frag; throws VulkanError and keeps the old pipeline.
void replacePresentShaders(const VulkanContext& ctx, Presenter& p, const PresentShaders& shaders);

void waitFrame(const VulkanContext& ctx, Presenter& p);
// After waitFrame: acquires the next image. False (and p.stale) when the swapchain is out of date;
// then nothing was acquired and the frame is skipped.
bool acquireImage(const VulkanContext& ctx, Presenter& p, uint32_t& image);
// After a successful acquire: resets the fence and begins p.frame.cmd.
VkCommandBuffer beginFrameCommands(const VulkanContext& ctx, Presenter& p);
// Records: target -> shader read, tone-map pass into `image` with `overlay` drawn on top, target back
// to COLOR_ATTACHMENT_OPTIMAL (where the renderer expects it).
void recordPresentPass(const VulkanContext& ctx, Presenter& p, const Image& target, uint32_t image,
                       const DisplaySettings& display, const std::function<void(VkCommandBuffer)>& overlay);
// What the last present showed, without the overlay: the window's size, 8-bit display values (sRGB-encoded
// as on screen), RGB, row 0 at the top.
struct DisplayCapture {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;
};
// Draws the present pass's image again (no frame in flight: after waitFrame) into an image of the
// swapchain's format and reads it back (the interaction benchmark's moving frames).
DisplayCapture captureDisplayed(const VulkanContext& ctx, Presenter& p, const Image& target,
                                const DisplaySettings& display);

// Ends p.frame.cmd, submits (waiting for the acquire, signalling the fence) and presents. OUT_OF_DATE and
// SUBOPTIMAL mark the swapchain stale; other errors throw.
void submitAndPresent(const VulkanContext& ctx, Presenter& p, uint32_t image);
// Ends p.frame.cmd and submits it with no image (a band of a still frame: nothing to show yet), signalling
// the fence.
void submitWithoutPresent(const VulkanContext& ctx, Presenter& p);

}  // namespace diffenv
