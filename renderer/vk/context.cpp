// context.cpp — instance/device creation, device listing, the validation-layer messenger, command slots.
#include "renderer/vk/context.h"

#include <cstdio>
#include <cstring>

#include "renderer/vk/check.h"
#include "renderer/vk/driver_quirks.h"

namespace diffenv {

namespace {

std::atomic<int> g_validationMessages{0};
const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

VKAPI_ATTR VkBool32 VKAPI_CALL onValidationMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                   VkDebugUtilsMessageTypeFlagsEXT,
                                                   const VkDebugUtilsMessengerCallbackDataEXT* data, void*) {
  if (severity >= VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT) {
    g_validationMessages++;
    std::fprintf(stderr, "diffenv: validation: %s\n", data->pMessage ? data->pMessage : "(no message)");
  }
  return VK_FALSE;
}

bool hasLayer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

// The messenger for the validation layer's warnings and errors. `instanceCalls`: the one chained into
// VkInstanceCreateInfo, so that what the layer reports inside vkCreateInstance and vkDestroyInstance
// (objects never destroyed: a VkDevice, a VkSurfaceKHR) is counted too instead of only being printed
// after the messenger is gone; it leaves out GENERAL messages, which there are the loader's own log
// (a missing driver already ends in one clear error).
VkDebugUtilsMessengerCreateInfoEXT messengerInfo(bool instanceCalls) {
  VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT |
                   (instanceCalls ? 0 : VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT);
  mi.pfnUserCallback = onValidationMessage;
  return mi;
}

VkInstance makeInstance(bool validation, std::vector<const char*> extensions) {
  applyDriverQuirks();  // before the driver loads: GALLIVM_PERF=no_quad_lod (docs/numerics.md)
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "diffenv";
  app.applicationVersion = VK_MAKE_VERSION(0, 1, 0);
  app.pEngineName = "diffenv";
  app.apiVersion = VK_API_VERSION_1_2;
  std::vector<const char*> layers;
  if (validation) {
    if (!hasLayer(kValidationLayer))
      throw VulkanError(
          "validation requested but VK_LAYER_KHRONOS_validation is not installed "
          "(Debian: vulkan-validationlayers)",
          VK_ERROR_LAYER_NOT_PRESENT);
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkDebugUtilsMessengerCreateInfoEXT chained = messengerInfo(true);
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  if (validation) ci.pNext = &chained;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = uint32_t(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = uint32_t(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    throw VulkanError(
        std::string("no Vulkan driver found (") + vkResultName(r) + "); install mesa-vulkan-drivers for lavapipe", r);
  VK_CHECK(r);
  return instance;
}

std::vector<VkPhysicalDevice> physicalDevices(VkInstance instance) {
  uint32_t n = 0;
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> devices(n);
  VK_CHECK(vkEnumeratePhysicalDevices(instance, &n, devices.data()));
  devices.resize(n);
  return devices;
}

std::string driverOf(VkPhysicalDevice pd, uint32_t apiVersion) {
  if (apiVersion < VK_API_VERSION_1_2) return "unknown driver";
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  props.pNext = &driver;
  vkGetPhysicalDeviceProperties2(pd, &props);
  std::string s = driver.driverName;
  if (driver.driverInfo[0]) s += std::string(" ") + driver.driverInfo;
  return s;
}

const char* typeName(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "cpu";
    default: return "other";
  }
}

int graphicsQueueFamily(VkPhysicalDevice pd) {
  uint32_t n = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, nullptr);
  std::vector<VkQueueFamilyProperties> families(n);
  vkGetPhysicalDeviceQueueFamilyProperties(pd, &n, families.data());
  for (uint32_t i = 0; i < n; ++i) {
    VkQueueFlags need = VK_QUEUE_GRAPHICS_BIT | VK_QUEUE_COMPUTE_BIT;
    if ((families[i].queueFlags & need) == need) return int(i);
  }
  return -1;
}

int rank(VkPhysicalDeviceType t) {
  switch (t) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

}  // namespace

int validationMessageCount() { return g_validationMessages.load(); }

std::vector<DeviceInfo> listDevices() {
  Owned instance{makeInstance(false, {}), [](VkInstance& i) { vkDestroyInstance(i, nullptr); }};
  std::vector<DeviceInfo> out;
  auto devices = physicalDevices(*instance);
  for (size_t i = 0; i < devices.size(); ++i) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(devices[i], &p);
    out.push_back({int(i), p.deviceName, typeName(p.deviceType), driverOf(devices[i], p.apiVersion), p.apiVersion,
                   p.limits.subPixelPrecisionBits});
  }
  return out;
}

VulkanContext createContext(const ContextOptions& options) {
  VulkanContext ctx;
  ctx.validation = options.validation;
  ctx.validationMessages = &g_validationMessages;
  ctx.instance = makeInstance(options.validation, options.instanceExtensions);
  OnFailure undo{[&] { destroyContext(ctx); }};
  if (options.validation) {
    auto create =
        (PFN_vkCreateDebugUtilsMessengerEXT)vkGetInstanceProcAddr(ctx.instance, "vkCreateDebugUtilsMessengerEXT");
    VkDebugUtilsMessengerCreateInfoEXT mi = messengerInfo(false);
    if (create) VK_CHECK(create(ctx.instance, &mi, nullptr, &ctx.messenger));
  }
  auto devices = physicalDevices(ctx.instance);
  if (devices.empty())
    throw VulkanError("no Vulkan device found; install mesa-vulkan-drivers for lavapipe",
                      VK_ERROR_INITIALIZATION_FAILED);
  int chosen = -1;
  if (options.deviceIndex >= 0) {
    if (options.deviceIndex >= int(devices.size()))
      throw VulkanError("--device " + std::to_string(options.deviceIndex) + ": only " + std::to_string(devices.size()) +
                            " Vulkan device(s); see `diffenv devices`",
                        VK_ERROR_INITIALIZATION_FAILED);
    chosen = options.deviceIndex;
  } else {
    int best = 1 << 30;
    for (size_t i = 0; i < devices.size(); ++i) {
      VkPhysicalDeviceProperties p;
      vkGetPhysicalDeviceProperties(devices[i], &p);
      if (p.apiVersion < VK_API_VERSION_1_2 || graphicsQueueFamily(devices[i]) < 0) continue;
      if (rank(p.deviceType) < best) best = rank(p.deviceType), chosen = int(i);
    }
    if (chosen < 0) throw VulkanError("no Vulkan 1.2 device with a graphics queue", VK_ERROR_INITIALIZATION_FAILED);
  }
  ctx.physicalDevice = devices[chosen];
  vkGetPhysicalDeviceProperties(ctx.physicalDevice, &ctx.properties);
  vkGetPhysicalDeviceMemoryProperties(ctx.physicalDevice, &ctx.memory);
  if (ctx.properties.apiVersion < VK_API_VERSION_1_2)
    throw VulkanError(std::string(ctx.properties.deviceName) + " supports only Vulkan " +
                          std::to_string(VK_API_VERSION_MAJOR(ctx.properties.apiVersion)) + "." +
                          std::to_string(VK_API_VERSION_MINOR(ctx.properties.apiVersion)) + "; diffenv needs 1.2",
                      VK_ERROR_INCOMPATIBLE_DRIVER);
  ctx.driverName = driverOf(ctx.physicalDevice, ctx.properties.apiVersion);
  int family = graphicsQueueFamily(ctx.physicalDevice);
  if (family < 0)
    throw VulkanError(std::string(ctx.properties.deviceName) + " has no graphics+compute queue",
                      VK_ERROR_INITIALIZATION_FAILED);
  ctx.queueFamily = uint32_t(family);

  float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
  qi.queueFamilyIndex = ctx.queueFamily;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  std::vector<const char*> extensions;
  if (options.swapchain) extensions.push_back(VK_KHR_SWAPCHAIN_EXTENSION_NAME);
  VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
  di.queueCreateInfoCount = 1;
  di.pQueueCreateInfos = &qi;
  di.enabledExtensionCount = uint32_t(extensions.size());
  di.ppEnabledExtensionNames = extensions.data();
  VK_CHECK(vkCreateDevice(ctx.physicalDevice, &di, nullptr, &ctx.device));
  vkGetDeviceQueue(ctx.device, ctx.queueFamily, 0, &ctx.queue);
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  pi.queueFamilyIndex = ctx.queueFamily;
  VK_CHECK(vkCreateCommandPool(ctx.device, &pi, nullptr, &ctx.commandPool));
  return ctx;
}

void destroyContext(VulkanContext& ctx) {
  if (ctx.device) {
    vkDeviceWaitIdle(ctx.device);
    if (ctx.commandPool) vkDestroyCommandPool(ctx.device, ctx.commandPool, nullptr);
    vkDestroyDevice(ctx.device, nullptr);
  }
  if (ctx.messenger) {
    auto destroy =
        (PFN_vkDestroyDebugUtilsMessengerEXT)vkGetInstanceProcAddr(ctx.instance, "vkDestroyDebugUtilsMessengerEXT");
    if (destroy) destroy(ctx.instance, ctx.messenger, nullptr);
  }
  if (ctx.instance) vkDestroyInstance(ctx.instance, nullptr);
  ctx = VulkanContext{};
}

CommandSlot createCommandSlot(const VulkanContext& ctx, bool signalled) {
  CommandSlot slot;
  OnFailure undo{[&] { destroyCommandSlot(ctx, slot); }};
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = ctx.commandPool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 1;
  VK_CHECK(vkAllocateCommandBuffers(ctx.device, &ai, &slot.cmd));
  VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  if (signalled) fi.flags = VK_FENCE_CREATE_SIGNALED_BIT;
  VK_CHECK(vkCreateFence(ctx.device, &fi, nullptr, &slot.fence));
  return slot;
}

void destroyCommandSlot(const VulkanContext& ctx, CommandSlot& slot) {
  if (slot.fence) vkDestroyFence(ctx.device, slot.fence, nullptr);
  if (slot.cmd) vkFreeCommandBuffers(ctx.device, ctx.commandPool, 1, &slot.cmd);
  slot = CommandSlot{};
}

VkCommandBuffer beginCommands(CommandSlot& slot) {
  VK_CHECK(vkResetCommandBuffer(slot.cmd, 0));
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
  VK_CHECK(vkBeginCommandBuffer(slot.cmd, &bi));
  return slot.cmd;
}

void submitAndWait(const VulkanContext& ctx, CommandSlot& slot, std::source_location where) {
  auto check = [&](const char* call, VkResult r) {
    if (r < 0) throwVulkanError(call, where.file_name(), int(where.line()), r);
  };
  check("vkEndCommandBuffer", vkEndCommandBuffer(slot.cmd));
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &slot.cmd;
  check("vkQueueSubmit", vkQueueSubmit(ctx.queue, 1, &si, slot.fence));
  check("vkWaitForFences", vkWaitForFences(ctx.device, 1, &slot.fence, VK_TRUE, UINT64_MAX));
  check("vkResetFences", vkResetFences(ctx.device, 1, &slot.fence));
}

}  // namespace diffenv
