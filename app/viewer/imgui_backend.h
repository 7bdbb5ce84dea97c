// imgui_backend.h — Dear ImGui context and its GLFW + Vulkan backends, drawing in the presenter's pass.
#pragma once
#include <cstdint>

#include <vulkan/vulkan.h>

#include "app/viewer/presenter.h"
#include "renderer/vk/context.h"

struct GLFWwindow;
struct ImFont;

namespace diffenv {

// The caption font's size in the atlas: captions are drawn at their own pixel size from it (downscaled).
inline constexpr float kCaptionAtlasPixels = 64.0f;

struct ImguiLayer {
  VkDescriptorPool pool = VK_NULL_HANDLE;
  ImFont* captionFont = nullptr;  // DejaVu Sans for the demo captions and figure labels (the panel: ImGui's own)
  bool context = false, glfw = false, vulkan = false;
  uint32_t minImageCount = 0;
};

// The window's callbacks (app/viewer/window.cpp) forward input to ImGui's GLFW backend.
ImguiLayer createImgui(const VulkanContext& ctx, GLFWwindow* window, const Presenter& presenter);
void destroyImgui(const VulkanContext& ctx, ImguiLayer& layer);

void imguiNewFrame();
// Draws the frame's ImGui::Render() output into the current pass.
void imguiRecord(VkCommandBuffer cmd);
// After a swapchain recreation.
void imguiSwapchainChanged(ImguiLayer& layer, const Presenter& presenter);

}  // namespace diffenv
