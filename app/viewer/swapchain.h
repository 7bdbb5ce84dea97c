// swapchain.h — the window's VkSwapchainKHR: format and present-mode choice, (re)creation.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/context.h"

namespace diffenv {

enum class PresentPreference { LowLatency, Vsync };  // MAILBOX > IMMEDIATE > FIFO, or FIFO

struct Swapchain {
  VkSwapchainKHR handle = VK_NULL_HANDLE;
  VkSurfaceFormatKHR format{};
  bool srgbFormat = false;  // the hardware applies the sRGB curve on write; the shader outputs linear
  VkPresentModeKHR presentMode = VK_PRESENT_MODE_FIFO_KHR;
  VkExtent2D extent{};
  uint32_t minImageCount = 2;
  std::vector<VkImage> images;
  std::vector<VkImageView> views;
  std::vector<VkSemaphore> renderDone;  // per image: the submit that draws it signals, present waits
};

// Picks a UNORM format (sRGB applied by the shader) if the surface has one, else an SRGB format.
VkSurfaceFormatKHR chooseSurfaceFormat(const VulkanContext& ctx, VkSurfaceKHR surface);

// Creates a swapchain of `format` for the framebuffer size (the surface's current extent wins when it
// has one). `old` is retired (passed as oldSwapchain) but not destroyed. The extent is never zero:
// callers do not create swapchains for minimised windows.
Swapchain createSwapchain(const VulkanContext& ctx, VkSurfaceKHR surface, VkSurfaceFormatKHR format,
                          PresentPreference pref, VkExtent2D framebuffer, VkSwapchainKHR old);
void destroySwapchain(const VulkanContext& ctx, Swapchain& s);

// The surface's current extent now (0x0 when minimised on platforms that report it).
VkExtent2D currentSurfaceExtent(const VulkanContext& ctx, VkSurfaceKHR surface, VkExtent2D framebuffer);

const char* presentModeName(VkPresentModeKHR m);

}  // namespace diffenv
