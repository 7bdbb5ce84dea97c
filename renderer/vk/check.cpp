// check.cpp — VkResult names and the VulkanError thrown by VK_CHECK.
#include "renderer/vk/check.h"

#include <cstring>

namespace diffenv {

const char* vkResultName(VkResult r) {
  switch (r) {
#define DE_CASE(x) \
  case x: return #x;
    DE_CASE(VK_SUCCESS)
    DE_CASE(VK_NOT_READY)
    DE_CASE(VK_TIMEOUT)
    DE_CASE(VK_EVENT_SET)
    DE_CASE(VK_EVENT_RESET)
    DE_CASE(VK_INCOMPLETE)
    DE_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    DE_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    DE_CASE(VK_ERROR_INITIALIZATION_FAILED)
    DE_CASE(VK_ERROR_DEVICE_LOST)
    DE_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    DE_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    DE_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    DE_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    DE_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    DE_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    DE_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    DE_CASE(VK_ERROR_FRAGMENTED_POOL)
    DE_CASE(VK_ERROR_UNKNOWN)
    DE_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    DE_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    DE_CASE(VK_ERROR_FRAGMENTATION)
    DE_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    DE_CASE(VK_ERROR_SURFACE_LOST_KHR)
    DE_CASE(VK_ERROR_NATIVE_WINDOW_IN_USE_KHR)
    DE_CASE(VK_SUBOPTIMAL_KHR)
    DE_CASE(VK_ERROR_OUT_OF_DATE_KHR)
    DE_CASE(VK_ERROR_INCOMPATIBLE_DISPLAY_KHR)
    DE_CASE(VK_ERROR_VALIDATION_FAILED_EXT)
#undef DE_CASE
    default: return "VK_RESULT_UNKNOWN";
  }
}

void throwVulkanError(const char* call, const char* file, int line, VkResult r) {
  const char* base = std::strrchr(file, '/');
  std::string where = base ? base + 1 : file;
  // Device loss ends every later call too: say what it means (and that nothing the user gave caused it).
  const char* hint =
      r == VK_ERROR_DEVICE_LOST ? " (the Vulkan device was lost: the driver crashed or the GPU was reset)" : "";
  throw VulkanError(
      std::string(call) + " failed at " + where + ":" + std::to_string(line) + ": " + vkResultName(r) + hint, r);
}

}  // namespace diffenv
