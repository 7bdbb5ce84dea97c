/* vk_memory_shim.c — an LD_PRELOAD library for tests/soak/long.sh: what the renderer holds in device memory.
 *
 * diffenv calls the Vulkan loader's exported functions, so a preloaded library defining vkAllocateMemory and
 * vkFreeMemory sees every allocation and forwards it (dlsym RTLD_NEXT). It keeps the live allocations (count,
 * bytes) and, when DIFFENV_MEMLOG=FILE is set, a thread appends one line a second to FILE:
 *   milliseconds live_allocations live_bytes allocations_so_far budget_used_bytes
 * budget_used_bytes is VK_EXT_memory_budget's heapUsage summed over the heaps where the device has the
 * extension, else -1. On lavapipe device memory is host memory (inside the RSS too), and its budget is the
 * process's, so the live bytes are the figure that says what the renderer keeps. Test code only.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <vulkan/vulkan.h>

#define NEXT(name) ((PFN_##name)dlsym(RTLD_NEXT, #name))

/* The live allocations' handles and sizes: a few hundred at most, so a plain array. */
static struct Live {
  uint64_t handle;
  VkDeviceSize size;
} * table;
static size_t used, capacity;
static pthread_mutex_t lock = PTHREAD_MUTEX_INITIALIZER;
static long total;
static unsigned long long liveBytes;
static VkPhysicalDevice physical = VK_NULL_HANDLE;
static int budget = -1; /* unknown, 0 no, 1 yes */

VKAPI_ATTR VkResult VKAPI_CALL vkAllocateMemory(VkDevice device, const VkMemoryAllocateInfo* info,
                                                const VkAllocationCallbacks* cb, VkDeviceMemory* memory) {
  VkResult r = NEXT(vkAllocateMemory)(device, info, cb, memory);
  if (r == VK_SUCCESS && memory && *memory) {
    pthread_mutex_lock(&lock);
    if (used == capacity) {
      size_t c = capacity ? 2 * capacity : 256;
      struct Live* t = realloc(table, c * sizeof *t);
      if (t) table = t, capacity = c;
    }
    if (used < capacity) {
      table[used].handle = (uint64_t)*memory;
      table[used].size = info->allocationSize;
      used++, total++;
      liveBytes += info->allocationSize;
    }
    pthread_mutex_unlock(&lock);
  }
  return r;
}

VKAPI_ATTR void VKAPI_CALL vkFreeMemory(VkDevice device, VkDeviceMemory memory, const VkAllocationCallbacks* cb) {
  if (memory) {
    pthread_mutex_lock(&lock);
    for (size_t i = 0; i < used; ++i)
      if (table[i].handle == (uint64_t)memory) {
        liveBytes -= table[i].size;
        table[i] = table[--used];
        break;
      }
    pthread_mutex_unlock(&lock);
  }
  NEXT(vkFreeMemory)(device, memory, cb);
}

VKAPI_ATTR VkResult VKAPI_CALL vkCreateDevice(VkPhysicalDevice pd, const VkDeviceCreateInfo* info,
                                              const VkAllocationCallbacks* cb, VkDevice* device) {
  VkResult r = NEXT(vkCreateDevice)(pd, info, cb, device);
  if (r == VK_SUCCESS) {
    /* Physical-device queries of a device extension need it supported, not enabled (Vulkan 1.1). */
    int has = 0;
    uint32_t n = 0;
    PFN_vkEnumerateDeviceExtensionProperties list = NEXT(vkEnumerateDeviceExtensionProperties);
    if (list && list(pd, NULL, &n, NULL) == VK_SUCCESS && n) {
      VkExtensionProperties* e = calloc(n, sizeof *e);
      if (e && list(pd, NULL, &n, e) == VK_SUCCESS)
        for (uint32_t k = 0; k < n; ++k) has |= strcmp(e[k].extensionName, VK_EXT_MEMORY_BUDGET_EXTENSION_NAME) == 0;
      free(e);
    }
    pthread_mutex_lock(&lock);
    physical = pd;
    budget = has;
    pthread_mutex_unlock(&lock);
  }
  return r;
}

static long long budgetUsed(void) {
  pthread_mutex_lock(&lock);
  VkPhysicalDevice pd = physical;
  int b = budget;
  pthread_mutex_unlock(&lock);
  if (pd == VK_NULL_HANDLE || b != 1) return -1;
  VkPhysicalDeviceMemoryBudgetPropertiesEXT mb = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_BUDGET_PROPERTIES_EXT};
  VkPhysicalDeviceMemoryProperties2 p = {VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MEMORY_PROPERTIES_2, &mb};
  PFN_vkGetPhysicalDeviceMemoryProperties2 get = NEXT(vkGetPhysicalDeviceMemoryProperties2);
  if (!get) return -1;
  get(pd, &p);
  long long used = 0;
  for (uint32_t h = 0; h < p.memoryProperties.memoryHeapCount; ++h) used += (long long)mb.heapUsage[h];
  return used;
}

static void* writer(void* arg) {
  const char* path = (const char*)arg;
  struct timespec t0, t;
  clock_gettime(CLOCK_MONOTONIC, &t0);
  for (;;) {
    sleep(1);
    clock_gettime(CLOCK_MONOTONIC, &t);
    long ms = (t.tv_sec - t0.tv_sec) * 1000 + (t.tv_nsec - t0.tv_nsec) / 1000000;
    pthread_mutex_lock(&lock);
    long n = (long)used, all = total;
    unsigned long long bytes = liveBytes;
    pthread_mutex_unlock(&lock);
    long long used = budgetUsed();
    FILE* f = fopen(path, "a");
    if (f) {
      fprintf(f, "%ld %ld %llu %ld %lld\n", ms, n, bytes, all, used);
      fclose(f);
    }
  }
  return NULL;
}

__attribute__((constructor)) static void start(void) {
  const char* path = getenv("DIFFENV_MEMLOG");
  if (!path || !*path) return;
  /* Only the viewer itself: child processes (none today) would write the same file. */
  unsetenv("DIFFENV_MEMLOG");
  static char copy[4096];
  snprintf(copy, sizeof copy, "%s", path);
  pthread_t th;
  pthread_attr_t a;
  pthread_attr_init(&a);
  pthread_attr_setdetachstate(&a, PTHREAD_CREATE_DETACHED);
  pthread_create(&th, &a, writer, copy);
  pthread_attr_destroy(&a);
}
