// check.h — VK_CHECK: throws VulkanError naming the call, file:line and the VkResult.
#pragma once
#include <stdexcept>
#include <string>

#include <vulkan/vulkan.h>

namespace diffenv {

// A Vulkan failure that is not the user's input: exit code 1.
struct VulkanError : std::runtime_error {
  VkResult result;
  VulkanError(const std::string& what, VkResult r) : std::runtime_error(what), result(r) {}
};

const char* vkResultName(VkResult r);
[[noreturn]] void throwVulkanError(const char* call, const char* file, int line, VkResult r);

}  // namespace diffenv

#define VK_CHECK(call)                                                                                  \
  do {                                                                                                  \
    VkResult vk_check_result_ = (call);                                                                 \
    if (vk_check_result_ < 0) ::diffenv::throwVulkanError(#call, __FILE__, __LINE__, vk_check_result_); \
  } while (0)
