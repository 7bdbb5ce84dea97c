// pyramid.h — the roughness pyramid on the GPU: one atlas holding the environment (level 0) and the levels
// built so far, the levels a shading asks for (and, in the background, the levels for every t), and their
// builds: the CPU's FFT build on a worker thread at low priority (nice 10), uploaded between frames, or
// prefilter.comp on the GPU in slices, so that a frame loop never waits for a build.
#pragma once
#include <functional>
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
  std::shared_ptr<const Environment> env;  // the host copy (level 0 and mips); the worker holds it too
  PyramidQuality quality;
  PyramidBuilder builder = PyramidBuilder::Cpu;  // Auto resolved for this device
  Image atlas;                                   // in SHADER_READ_ONLY_OPTIMAL between builds
  VkSampler sampler = VK_NULL_HANDLE;
  AtlasRect envRect;
  std::vector<GpuPyramidLevel> levels;  // resident, any order
  std::vector<double> wanted;           // what the last request resolved to, ascending
  PyramidNeeds needs;                   // the last request
  bool resolved = false;                // `wanted` is up to date with `needs`
  // Every t in [0, 1] (requestGpuPyramidRange): the levels from which prefiltered frames draw any t within
  // the tolerance (levelsForDistribution of everyRoughness()), built after `wanted`, nearest the t asked
  // for first.
  bool rangeWanted = false;
  bool rangeResolved = false;
  std::vector<double> range;  // ascending, once resolved
  // Called on the worker thread when a background task ends (the viewer wakes its event wait with it).
  std::function<void()> onBackgroundDone;
  uint64_t generation = 0;                // bumps with every new request
  uint64_t tableVersion = 0;              // bumps whenever the levels the shader sees change
  std::vector<PyramidBuildRecord> built;  // every level finished since the environment was set
  std::shared_ptr<GpuPyramidWork> work;
  std::shared_ptr<GpuPyramidCompute> compute;
};

// Starts an empty pyramid for `env` (nothing on the GPU until the first request needs it).
GpuPyramid createGpuPyramid(const VulkanContext& ctx, std::shared_ptr<const Environment> env,
                            const PyramidQuality& quality);
void destroyGpuPyramid(const VulkanContext& ctx, GpuPyramid& p);

// Asks for the levels `needs` shows (cheap when nothing changed; the textured distribution's levels are
// resolved by a later step).
void requestGpuPyramid(GpuPyramid& p, const PyramidNeeds& needs);
// Asks for (or drops) the levels of every t, built in the background after the ones `needs` shows.
void requestGpuPyramidRange(GpuPyramid& p, bool wanted);

// budgetMs < 0: builds every level `needs` asked for now, on this thread (a background task still running
// is waited for first). budgetMs >= 0: never waits for a build: takes what the worker finished (uploads
// it), gives it the next task (the CPU builder) or runs prefilter.comp for about budgetMs (the GPU
// builder). `frameLayout`/`frameSet`: set 0 of the frame (the GPU build reads the environment through it).
// May recreate the atlas (waits for the device first); returns true when the atlas changed, so that the
// caller rewrites its descriptors.
bool stepGpuPyramid(const VulkanContext& ctx, GpuPyramid& p, VkDescriptorSetLayout frameLayout,
                    VkDescriptorSet frameSet, double budgetMs);
// A build is running or due (a step would start or take one): a frame loop keeps calling stepGpuPyramid.
bool gpuPyramidBusy(const GpuPyramid& p);

// Every level asked for is built.
bool gpuPyramidReady(const GpuPyramid& p);
// Prefiltered frames draw what `needs` shows within the pyramid's tolerance now: every t is a built level
// or lies between two built levels with no level of the range between them.
bool gpuPyramidCovers(const GpuPyramid& p, const PyramidNeeds& needs);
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
// The build's estimates for the levels asked for, the largest over them: the first frame's display RMS error
// and one corrected sample's variance (display units). False when a level has none (GPU builds) or is not
// built.
bool gpuPyramidErrorEstimate(const GpuPyramid& p, double& rms, double& variance);
// "t=0.25 256x129 nodes 33.0 k 12.3 ms cpu; ..." for the levels asked for.
std::string describeGpuPyramid(const GpuPyramid& p);

// Host copy of a resident level's nodes (tests): (H + 1) rows of W, RGB.
PyramidLevelData readbackPyramidLevel(const VulkanContext& ctx, const GpuPyramid& p, double t);

}  // namespace diffenv
