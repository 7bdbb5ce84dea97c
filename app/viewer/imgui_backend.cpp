// imgui_backend.cpp — ImGui backend setup: descriptor pool, font upload, HiDPI scale, no imgui.ini.
#include "app/viewer/imgui_backend.h"

#include <stdexcept>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>

#include "app/cli/text_overlay.h"
#include "renderer/vk/check.h"
#include "renderer/vk/descriptors.h"
#include "renderer/vk/lifetime.h"

namespace diffenv {

namespace {

void checkVk(VkResult r) {
  if (r < 0) throwVulkanError("ImGui Vulkan backend", __FILE__, __LINE__, r);
}

}  // namespace

ImguiLayer createImgui(const VulkanContext& ctx, GLFWwindow* window, const Presenter& presenter) {
  ImguiLayer layer;
  OnFailure undo{[&] { destroyImgui(ctx, layer); }};
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  layer.context = true;
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;    // panel state lives in viewer.json, not an imgui.ini in the working directory
  io.Fonts->AddFontDefault();  // the panel keeps ImGui's own font (Fonts[0])
  ImFontConfig captions;       // the captions' TrueType font, the same file the headless frames use
  captions.OversampleH = 2;
  layer.captionFont = io.Fonts->AddFontFromFileTTF(textFontPath().c_str(), kCaptionAtlasPixels, &captions);
  if (!layer.captionFont) throw std::runtime_error("cannot load the caption font " + textFontPath());
  ImGui::StyleColorsDark();
  // HiDPI: where the framebuffer is larger than the window (macOS, Wayland) ImGui already renders at
  // the framebuffer's density; where it is not (X11 with Xft.dpi, Windows) the text is scaled up.
  float sx = 1.0f, sy = 1.0f;
  glfwGetWindowContentScale(window, &sx, &sy);
  int ww = 0, wh = 0, fw = 0, fh = 0;
  glfwGetWindowSize(window, &ww, &wh);
  glfwGetFramebufferSize(window, &fw, &fh);
  float framebufferScale = (wh > 0 && fh > 0) ? float(fh) / float(wh) : 1.0f;
  float uiScale = sy / framebufferScale;
  if (uiScale > 1.25f) {
    io.FontGlobalScale = uiScale;
    ImGui::GetStyle().ScaleAllSizes(uiScale);
  }
  if (!ImGui_ImplGlfw_InitForVulkan(window, false))
    throw VulkanError("ImGui GLFW backend init failed", VK_ERROR_INITIALIZATION_FAILED);
  layer.glfw = true;

  const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 4};  // the font texture's and spares
  layer.pool = createDescriptorPool(ctx, 4, &size, 1, VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT);

  ImGui_ImplVulkan_InitInfo info{};
  info.Instance = ctx.instance;
  info.PhysicalDevice = ctx.physicalDevice;
  info.Device = ctx.device;
  info.QueueFamily = ctx.queueFamily;
  info.Queue = ctx.queue;
  info.DescriptorPool = layer.pool;
  info.Subpass = 0;
  info.MinImageCount = presenter.swapchain.minImageCount;
  info.ImageCount = uint32_t(presenter.swapchain.images.size());
  info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
  info.CheckVkResultFn = checkVk;
  if (!ImGui_ImplVulkan_Init(&info, presenter.pass))
    throw VulkanError("ImGui Vulkan backend init failed", VK_ERROR_INITIALIZATION_FAILED);
  layer.vulkan = true;
  layer.minImageCount = info.MinImageCount;
  bool fonts = false;
  submitNow(ctx, [&](VkCommandBuffer cmd) { fonts = ImGui_ImplVulkan_CreateFontsTexture(cmd); });
  if (!fonts) throw VulkanError("ImGui font upload failed", VK_ERROR_INITIALIZATION_FAILED);
  ImGui_ImplVulkan_DestroyFontUploadObjects();
  return layer;
}

void destroyImgui(const VulkanContext& ctx, ImguiLayer& layer) {
  if (ctx.device) vkDeviceWaitIdle(ctx.device);
  if (layer.vulkan) ImGui_ImplVulkan_Shutdown();
  if (layer.glfw) ImGui_ImplGlfw_Shutdown();
  if (layer.context) ImGui::DestroyContext();
  if (layer.pool) vkDestroyDescriptorPool(ctx.device, layer.pool, nullptr);
  layer = ImguiLayer{};
}

void imguiNewFrame() {
  ImGui_ImplVulkan_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void imguiRecord(VkCommandBuffer cmd) {
  if (ImDrawData* d = ImGui::GetDrawData()) ImGui_ImplVulkan_RenderDrawData(d, cmd);
}

void imguiSwapchainChanged(ImguiLayer& layer, const Presenter& presenter) {
  if (layer.vulkan && presenter.swapchain.minImageCount != layer.minImageCount) {
    ImGui_ImplVulkan_SetMinImageCount(presenter.swapchain.minImageCount);
    layer.minImageCount = presenter.swapchain.minImageCount;
  }
}

}  // namespace diffenv
