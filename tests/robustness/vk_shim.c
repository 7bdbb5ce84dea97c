/* vk_shim.c — an LD_PRELOAD library for vulkan_test.sh: fakes the Vulkan failures lavapipe never has.
 *
 * diffenv calls the Vulkan loader's exported functions, so a preloaded library that defines the same
 * names is called instead and forwards to the loader (dlsym RTLD_NEXT) unless told otherwise:
 *   DIFFENV_SHIM_LOSE_AFTER=N   the (N+1)-th vkQueueSubmit and every later one, and every vkWaitForFences,
 *                               vkDeviceWaitIdle and vkQueueWaitIdle after it, return VK_ERROR_DEVICE_LOST
 *                               (nothing is submitted: the driver itself stays healthy)
 *   DIFFENV_SHIM_SKIP=NAME      vkDestroySampler or vkDestroyDevice does nothing: an object leaks, which
 *                               the validation layer must report (at vkDestroyDevice, or at vkDestroyInstance)
 * Test code only; never linked into diffenv.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include <vulkan/vulkan.h>

static atomic_int submits;
static atomic_int lost;

static int loseAfter(void) {
  const char* v = getenv("DIFFENV_SHIM_LOSE_AFTER");
  return v && *v ? atoi(v) : -1;
}

static int skipping(const char* name) {
  const char* v = getenv("DIFFENV_SHIM_SKIP");
  return v && strcmp(v, name) == 0;
}

#define NEXT(name) ((PFN_##name)dlsym(RTLD_NEXT, #name))

VKAPI_ATTR VkResult VKAPI_CALL vkQueueSubmit(VkQueue queue, uint32_t count, const VkSubmitInfo* submits_,
                                             VkFence fence) {
  int n = loseAfter();
  if (n >= 0 && atomic_fetch_add(&submits, 1) >= n) {
    atomic_store(&lost, 1);
    return VK_ERROR_DEVICE_LOST;
  }
  return NEXT(vkQueueSubmit)(queue, count, submits_, fence);
}

VKAPI_ATTR VkResult VKAPI_CALL vkWaitForFences(VkDevice device, uint32_t count, const VkFence* fences, VkBool32 all,
                                               uint64_t timeout) {
  if (atomic_load(&lost)) return VK_ERROR_DEVICE_LOST;
  return NEXT(vkWaitForFences)(device, count, fences, all, timeout);
}

VKAPI_ATTR VkResult VKAPI_CALL vkDeviceWaitIdle(VkDevice device) {
  VkResult r = NEXT(vkDeviceWaitIdle)(device); /* still wait: what was really submitted must finish */
  return atomic_load(&lost) ? VK_ERROR_DEVICE_LOST : r;
}

VKAPI_ATTR VkResult VKAPI_CALL vkQueueWaitIdle(VkQueue queue) {
  VkResult r = NEXT(vkQueueWaitIdle)(queue);
  return atomic_load(&lost) ? VK_ERROR_DEVICE_LOST : r;
}

VKAPI_ATTR void VKAPI_CALL vkDestroySampler(VkDevice device, VkSampler sampler, const VkAllocationCallbacks* a) {
  if (skipping("vkDestroySampler")) return;
  NEXT(vkDestroySampler)(device, sampler, a);
}

VKAPI_ATTR void VKAPI_CALL vkDestroyDevice(VkDevice device, const VkAllocationCallbacks* a) {
  if (skipping("vkDestroyDevice")) return;
  NEXT(vkDestroyDevice)(device, a);
}
