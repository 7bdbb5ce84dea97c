// context.h — the Vulkan instance, physical device choice, device, queue and command pool.
#pragma once
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

namespace diffenv {

struct ContextOptions {
  int deviceIndex = -1;     // -1: a discrete or integrated GPU if present, else the first (e.g. lavapipe)
  bool validation = false;  // VK_LAYER_KHRONOS_validation with a messenger that counts messages
  std::vector<const char*> instanceExtensions;  // e.g. the surface extensions GLFW asks for
  bool swapchain = false;                       // enable VK_KHR_swapchain on the device
};

struct VulkanContext {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physicalDevice = VK_NULL_HANDLE;
  VkPhysicalDeviceProperties properties{};
  VkPhysicalDeviceMemoryProperties memory{};
  std::string driverName;  // VkPhysicalDeviceDriverProperties::driverName + driverInfo
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  VkQueue queue = VK_NULL_HANDLE;
  VkCommandPool commandPool = VK_NULL_HANDLE;
  bool validation = false;
  std::atomic<int>* validationMessages = nullptr;  // errors + warnings reported by the layer
};

struct DeviceInfo {
  int index;
  std::string name;
  std::string type;    // "discrete", "integrated", "virtual", "cpu", "other"
  std::string driver;  // driver name and info
  uint32_t apiVersion;
};

// Throws VulkanError (no device, no layer, ...) with a clear message.
VulkanContext createContext(const ContextOptions& options);
void destroyContext(VulkanContext& ctx);

// Every physical device the loader reports (creates and destroys its own instance).
std::vector<DeviceInfo> listDevices();

// Validation messages seen so far by all contexts of this process.
int validationMessageCount();

// Records a one-time command buffer, submits it and waits.
template <class F>
void submitNow(const VulkanContext& ctx, F&& record);
VkCommandBuffer beginOneShot(const VulkanContext& ctx);
void endOneShot(const VulkanContext& ctx, VkCommandBuffer cmd);

template <class F>
void submitNow(const VulkanContext& ctx, F&& record) {
  VkCommandBuffer cmd = beginOneShot(ctx);
  record(cmd);
  endOneShot(ctx, cmd);
}

}  // namespace diffenv
