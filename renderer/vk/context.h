// context.h — the Vulkan instance, physical device choice, device, queue and command pool; submitting work.
#pragma once
#include <atomic>
#include <cstdint>
#include <source_location>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/vk/lifetime.h"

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
  uint32_t subPixelBits = 0;  // VkPhysicalDeviceLimits::subPixelPrecisionBits (reference --subpixel-bits)
};

// Throws VulkanError (no device, no layer, ...) with a clear message.
VulkanContext createContext(const ContextOptions& options);
void destroyContext(VulkanContext& ctx);

// Every physical device the loader reports (creates and destroys its own instance).
std::vector<DeviceInfo> listDevices();

// Validation messages seen so far by all contexts of this process.
int validationMessageCount();

// One-shot and repeated submissions share this: a primary command buffer from the context's pool and
// a fence. Record with beginCommands, then submitAndWait; the slot can be begun again afterwards.
struct CommandSlot {
  VkCommandBuffer cmd = VK_NULL_HANDLE;
  VkFence fence = VK_NULL_HANDLE;
};
// `signalled`: the fence starts signalled (a frame loop that waits before its first submission).
CommandSlot createCommandSlot(const VulkanContext& ctx, bool signalled = false);
void destroyCommandSlot(const VulkanContext& ctx, CommandSlot& slot);
// Resets the command buffer and begins it for one submission (ONE_TIME_SUBMIT).
VkCommandBuffer beginCommands(CommandSlot& slot);
// Ends the command buffer, submits it, waits for the fence and resets it. Throws VulkanError naming
// the failed call and `where` (the caller's file:line: a lost device says which submission it hit).
void submitAndWait(const VulkanContext& ctx, CommandSlot& slot,
                   std::source_location where = std::source_location::current());

// Records `record(cmd)` into a command buffer of its own, submits it and waits; the command buffer and
// fence are freed on every exit path.
template <class F>
void submitNow(const VulkanContext& ctx, F&& record, std::source_location where = std::source_location::current()) {
  Owned slot{createCommandSlot(ctx), [&ctx](CommandSlot& s) { destroyCommandSlot(ctx, s); }};
  record(beginCommands(*slot));
  submitAndWait(ctx, *slot, where);
}

}  // namespace diffenv
