// swapchain.cpp — surface queries, swapchain creation with its views and semaphores.
#include "app/viewer/swapchain.h"

#include <algorithm>

#include "renderer/vk/check.h"
#include "renderer/vk/lifetime.h"

namespace diffenv {

namespace {

VkSurfaceCapabilitiesKHR capabilities(const VulkanContext& ctx, VkSurfaceKHR surface) {
  VkSurfaceCapabilitiesKHR caps;
  VK_CHECK(vkGetPhysicalDeviceSurfaceCapabilitiesKHR(ctx.physicalDevice, surface, &caps));
  return caps;
}

VkExtent2D clampExtent(const VkSurfaceCapabilitiesKHR& caps, VkExtent2D fb) {
  if (caps.currentExtent.width != UINT32_MAX) return caps.currentExtent;
  return {std::clamp(fb.width, caps.minImageExtent.width, caps.maxImageExtent.width),
          std::clamp(fb.height, caps.minImageExtent.height, caps.maxImageExtent.height)};
}

VkPresentModeKHR choosePresentMode(const VulkanContext& ctx, VkSurfaceKHR surface, PresentPreference pref) {
  if (pref == PresentPreference::Vsync) return VK_PRESENT_MODE_FIFO_KHR;  // always supported
  uint32_t n = 0;
  VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physicalDevice, surface, &n, nullptr));
  std::vector<VkPresentModeKHR> modes(n);
  VK_CHECK(vkGetPhysicalDeviceSurfacePresentModesKHR(ctx.physicalDevice, surface, &n, modes.data()));
  for (VkPresentModeKHR want : {VK_PRESENT_MODE_MAILBOX_KHR, VK_PRESENT_MODE_IMMEDIATE_KHR})
    if (std::find(modes.begin(), modes.end(), want) != modes.end()) return want;
  return VK_PRESENT_MODE_FIFO_KHR;
}

}  // namespace

const char* presentModeName(VkPresentModeKHR m) {
  switch (m) {
    case VK_PRESENT_MODE_MAILBOX_KHR: return "mailbox";
    case VK_PRESENT_MODE_IMMEDIATE_KHR: return "immediate";
    case VK_PRESENT_MODE_FIFO_RELAXED_KHR: return "fifo-relaxed";
    default: return "fifo";
  }
}

VkSurfaceFormatKHR chooseSurfaceFormat(const VulkanContext& ctx, VkSurfaceKHR surface) {
  uint32_t n = 0;
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice, surface, &n, nullptr));
  std::vector<VkSurfaceFormatKHR> formats(n);
  VK_CHECK(vkGetPhysicalDeviceSurfaceFormatsKHR(ctx.physicalDevice, surface, &n, formats.data()));
  if (formats.empty()) throw VulkanError("the window surface reports no formats", VK_ERROR_FORMAT_NOT_SUPPORTED);
  for (VkFormat want : {VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_A8B8G8R8_UNORM_PACK32})
    for (const VkSurfaceFormatKHR& f : formats)
      if (f.format == want && f.colorSpace == VK_COLOR_SPACE_SRGB_NONLINEAR_KHR) return f;
  for (VkFormat want : {VK_FORMAT_B8G8R8A8_SRGB, VK_FORMAT_R8G8B8A8_SRGB})
    for (const VkSurfaceFormatKHR& f : formats)
      if (f.format == want) return f;
  return formats[0];
}

VkExtent2D currentSurfaceExtent(const VulkanContext& ctx, VkSurfaceKHR surface, VkExtent2D framebuffer) {
  return clampExtent(capabilities(ctx, surface), framebuffer);
}

Swapchain createSwapchain(const VulkanContext& ctx, VkSurfaceKHR surface, VkSurfaceFormatKHR format,
                          PresentPreference pref, VkExtent2D framebuffer, VkSwapchainKHR old) {
  Swapchain s;
  s.format = format;
  s.srgbFormat = format.format == VK_FORMAT_B8G8R8A8_SRGB || format.format == VK_FORMAT_R8G8B8A8_SRGB;
  s.presentMode = choosePresentMode(ctx, surface, pref);
  // Query right before creating, so the extent matches the surface even during a burst of resizes.
  VkSurfaceCapabilitiesKHR caps = capabilities(ctx, surface);
  s.extent = clampExtent(caps, framebuffer);
  if (s.extent.width == 0 || s.extent.height == 0)
    throw VulkanError("swapchain requested for a zero-size window", VK_ERROR_OUT_OF_DATE_KHR);
  s.minImageCount = caps.minImageCount + 1;
  if (caps.maxImageCount > 0) s.minImageCount = std::min(s.minImageCount, caps.maxImageCount);
  s.minImageCount = std::max(s.minImageCount, 2u);
  VkSwapchainCreateInfoKHR ci{VK_STRUCTURE_TYPE_SWAPCHAIN_CREATE_INFO_KHR};
  ci.surface = surface;
  ci.minImageCount = s.minImageCount;
  ci.imageFormat = format.format;
  ci.imageColorSpace = format.colorSpace;
  ci.imageExtent = s.extent;
  ci.imageArrayLayers = 1;
  ci.imageUsage = VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT;
  ci.imageSharingMode = VK_SHARING_MODE_EXCLUSIVE;
  ci.preTransform = (caps.supportedTransforms & VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR)
                        ? VK_SURFACE_TRANSFORM_IDENTITY_BIT_KHR
                        : caps.currentTransform;
  ci.compositeAlpha = VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR;
  for (VkCompositeAlphaFlagBitsKHR a :
       {VK_COMPOSITE_ALPHA_OPAQUE_BIT_KHR, VK_COMPOSITE_ALPHA_INHERIT_BIT_KHR,
        VK_COMPOSITE_ALPHA_PRE_MULTIPLIED_BIT_KHR, VK_COMPOSITE_ALPHA_POST_MULTIPLIED_BIT_KHR})
    if (caps.supportedCompositeAlpha & a) {
      ci.compositeAlpha = a;
      break;
    }
  ci.presentMode = s.presentMode;
  ci.clipped = VK_TRUE;
  ci.oldSwapchain = old;
  OnFailure undo{[&] { destroySwapchain(ctx, s); }};
  VK_CHECK(vkCreateSwapchainKHR(ctx.device, &ci, nullptr, &s.handle));
  uint32_t n = 0;
  VK_CHECK(vkGetSwapchainImagesKHR(ctx.device, s.handle, &n, nullptr));
  s.images.resize(n);
  VK_CHECK(vkGetSwapchainImagesKHR(ctx.device, s.handle, &n, s.images.data()));
  for (VkImage img : s.images) {
    VkImageViewCreateInfo vi{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
    vi.image = img;
    vi.viewType = VK_IMAGE_VIEW_TYPE_2D;
    vi.format = format.format;
    vi.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    VkImageView view;
    VK_CHECK(vkCreateImageView(ctx.device, &vi, nullptr, &view));
    s.views.push_back(view);
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    VkSemaphore sem;
    VK_CHECK(vkCreateSemaphore(ctx.device, &si, nullptr, &sem));
    s.renderDone.push_back(sem);
  }
  return s;
}

void destroySwapchain(const VulkanContext& ctx, Swapchain& s) {
  for (VkSemaphore sem : s.renderDone) vkDestroySemaphore(ctx.device, sem, nullptr);
  for (VkImageView v : s.views) vkDestroyImageView(ctx.device, v, nullptr);
  if (s.handle) vkDestroySwapchainKHR(ctx.device, s.handle, nullptr);
  s = Swapchain{};
}

}  // namespace diffenv
