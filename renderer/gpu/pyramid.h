// pyramid.h — the roughness pyramid on the GPU: one atlas holding the environment (level 0) and the levels
// built so far, the levels a shading asks for, and their builds in slices (the CPU's FFT build, uploaded,
// or prefilter.comp on the GPU), so that a frame loop can build between frames and never stall.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <vulkan/vulkan.h>

#include "renderer/cpu/pyramid.h"
#include "renderer/gpu/environment.h"
#include "renderer/vk/resources.h"
#include "shading_params.h"

namespace diffenv {

struct GpuPyramidLevel {
  double t = 0.0;  // as a float: what the shader compares
  PyramidGrid grid;
  AtlasRect rect;      // in the atlas, margins included
  bool ready = false;  // built (a GPU build writes into its rect before it is ready)
  PyramidBuilder builtBy = PyramidBuilder::Cpu;
  double buildMs = 0.0;
  uint64_t lastWanted = 0;  // request generation that last asked for it (eviction keeps the recent ones)
  // From the CPU build (PyramidLevelData): display-space error between nodes, and one corrected
  // sample's variance; 0 when not estimated (GPU builds).
  double interpolationMse = 0.0, correctionVariance = 0.0;
};

// What one finished level cost (the log line and the bench).
struct PyramidBuildRecord {
  double t = 0.0;
  PyramidGrid grid;
  PyramidBuilder builtBy = PyramidBuilder::Cpu;
  double ms = 0.0;
};

struct GpuPyramidCompute;  // prefilter.comp's pipeline (pyramid.cpp)
struct GpuPyramidWork;     // the level being built and the queue (pyramid.cpp)

struct GpuPyramid {
  const Environment* env = nullptr;  // the host copy the renderer keeps (level 0 and mips)
  PyramidQuality quality;
  PyramidBuilder builder = PyramidBuilder::Cpu;  // Auto resolved for this device
  Image atlas;                                   // in SHADER_READ_ONLY_OPTIMAL between builds
  VkSampler sampler = VK_NULL_HANDLE;
  AtlasRect envRect;
  std::vector<GpuPyramidLevel> levels;    // resident, any order
  std::vector<double> wanted;             // what the last request resolved to, ascending
  PyramidNeeds needs;                     // the last request
  bool resolved = false;                  // `wanted` is up to date with `needs`
  uint64_t generation = 0;                // bumps with every new request
  uint64_t tableVersion = 0;              // bumps whenever the levels the shader sees change
  std::vector<PyramidBuildRecord> built;  // every level finished since the environment was set
  std::shared_ptr<GpuPyramidWork> work;
  std::shared_ptr<GpuPyramidCompute> compute;
};

// Starts an empty pyramid for `env` (nothing on the GPU until the first request needs it).
GpuPyramid createGpuPyramid(const VulkanContext& ctx, const Environment& env, const PyramidQuality& quality);
void destroyGpuPyramid(const VulkanContext& ctx, GpuPyramid& p);

// Asks for the levels `needs` shows (cheap when nothing changed; the textured distribution's levels are
// resolved by the next step).
void requestGpuPyramid(GpuPyramid& p, const PyramidNeeds& needs);

// Builds for about budgetMs (< 0: everything asked for). `frameLayout`/`frameSet`: set 0 of the frame (the
// GPU build reads the environment through it). May recreate the atlas (waits for the device first);
// returns true when the atlas changed, so that the caller rewrites its descriptors.
bool stepGpuPyramid(const VulkanContext& ctx, GpuPyramid& p, VkDescriptorSetLayout frameLayout,
                    VkDescriptorSet frameSet, double budgetMs);

// Every level asked for is built.
bool gpuPyramidReady(const GpuPyramid& p);
// The shader can interpolate every asked-for t between resident levels (possibly not the exact ones yet).
bool gpuPyramidUsable(const GpuPyramid& p);
// Ready levels in the table the shader reads (PyramidParams), level 0 included.
gpu::PyramidParams gpuPyramidParams(const GpuPyramid& p);
VkDeviceSize gpuPyramidBytes(const GpuPyramid& p);
// How many corrected samples per pixel the first (pyramid) frame is worth, for the levels asked for: the
// largest over them of 4 x variance / error (variance / error is the optimal weight, the factor a margin
// that keeps the running mean below the first frame's error; docs/performance.md). Levels without an
// estimate count 1e4.
double gpuPyramidFirstFrameSamples(const GpuPyramid& p);
// "t=0.25 256x129 nodes 33.0 k 12.3 ms cpu; ..." for the levels asked for.
std::string describeGpuPyramid(const GpuPyramid& p);

// Host copy of a resident level's nodes (tests): (H + 1) rows of W, RGB.
PyramidLevelData readbackPyramidLevel(const VulkanContext& ctx, const GpuPyramid& p, double t);

}  // namespace diffenv
