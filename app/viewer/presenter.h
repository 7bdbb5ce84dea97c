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
#include "shading_params.h"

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
  VkPipeline pipelines[DE_TONEMAP_COUNT] = {};  // present.frag with kTonemap specialised to DE_TONEMAP_*
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet set = VK_NULL_HANDLE;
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
// Hot reload of present.vert/.frag; throws VulkanError and keeps the old pipelines.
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
// Ends p.frame.cmd, submits (waiting for the acquire, signalling the fence) and presents. OUT_OF_DATE and
// SUBOPTIMAL mark the swapchain stale; other errors throw.
void submitAndPresent(const VulkanContext& ctx, Presenter& p, uint32_t image);

}  // namespace diffenv
