// pyramid.cpp — the pyramid's atlas, its requests and its builds: CPU (FFT, on a worker thread, uploaded) or
// GPU (prefilter.comp in slices).
#include "renderer/gpu/pyramid.h"

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <future>
#include <optional>

#include "prefilter.comp.h"
#include "renderer/core/result.h"
#include "renderer/gpu/pipelines.h"
#include "renderer/gpu/readback.h"
#include "renderer/vk/check.h"
#include "renderer/vk/descriptors.h"
#include "renderer/vk/lifetime.h"

namespace diffenv {

// prefilter.comp's objects: made on the first GPU build.
struct GpuPyramidCompute {
  VkDescriptorSetLayout atlasLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VkDescriptorSet atlasSet = VK_NULL_HANDLE;
  VkImageView boundView = VK_NULL_HANDLE;  // the atlas view atlasSet points at
  Buffer ringNodes;                        // the level being built: nodes per ring for every row
};

// What one background task is and what it gave.
enum class TaskKind { Spectra, TexturePlan, RangePlan, Level };

struct TaskResult {
  std::shared_ptr<const PyramidSpectra> spectra;  // Spectra
  std::vector<double> levels;                     // TexturePlan, RangePlan
  std::optional<PyramidLevelData> level;          // Level (none when cancelled)
};

struct PyramidTask {
  TaskKind kind = TaskKind::Spectra;
  double t = 0.0;                      // Level
  RoughnessDistribution distribution;  // TexturePlan
  std::shared_ptr<std::atomic<bool>> cancel;
  std::future<TaskResult> result;
};

struct GpuPyramidWork {
  std::shared_ptr<const PyramidSpectra> spectra;  // the environment's rows along u, for CPU builds
  std::optional<PyramidTask> task;                // the worker's task (one at a time)
  RoughnessDistribution cachedDistribution;       // levelsForDistribution's last answer
  std::vector<double> cachedLevels;
  // prefilter.comp's level in progress (the GPU builder): its t (< 0: none), rows done, rings, time.
  double gpuT = -1.0;
  uint32_t gpuRow = 0;
  uint32_t gpuRings = 0;
  double gpuMs = 0.0;
  std::vector<std::pair<double, PyramidGrid>> grids;  // pyramidGridFor's answers (it walks the divisors)

  ~GpuPyramidWork() {
    if (task) {
      task->cancel->store(true);
      task->result.wait();  // a level stops within a slice of its build; a plan runs to its end
    }
  }
};

namespace {

constexpr uint32_t kMaxLevels = DE_PYRAMID_MAX_LEVELS - 1;  // level 0 is the environment
constexpr double kMaxAtlasBytes = 256.0 * 1048576.0;        // levels not asked for are dropped beyond this
constexpr double kWorkerSliceMs = 50.0;  // how often a background level build looks at its cancel flag

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

bool contains(const std::vector<double>& v, double t) { return std::find(v.begin(), v.end(), t) != v.end(); }

int findLevel(const GpuPyramid& p, double t) {
  for (size_t i = 0; i < p.levels.size(); ++i)
    if (p.levels[i].t == t) return int(i);
  return -1;
}

bool isReady(const GpuPyramid& p, double t) {
  const int i = findLevel(p, t);
  return i >= 0 && p.levels[i].ready;
}

void releaseCompute(const VulkanContext& ctx, GpuPyramidCompute& c) {
  destroyBuffer(ctx, c.ringNodes);
  if (c.pool) vkDestroyDescriptorPool(ctx.device, c.pool, nullptr);
  if (c.pipeline) vkDestroyPipeline(ctx.device, c.pipeline, nullptr);
  if (c.layout) vkDestroyPipelineLayout(ctx.device, c.layout, nullptr);
  if (c.atlasLayout) vkDestroyDescriptorSetLayout(ctx.device, c.atlasLayout, nullptr);
  c = GpuPyramidCompute{};
}

// Set 1 of prefilter.comp: the atlas it writes and the ring counts it reads.
DescriptorLayoutBuilder prefilterSetBindings() {
  return DescriptorLayoutBuilder{}
      .add(DE_BINDING_PREFILTER_ATLAS, VK_DESCRIPTOR_TYPE_STORAGE_IMAGE, VK_SHADER_STAGE_COMPUTE_BIT)
      .add(DE_BINDING_PREFILTER_RING_NODES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, VK_SHADER_STAGE_COMPUTE_BIT);
}

GpuPyramidCompute& computeFor(const VulkanContext& ctx, GpuPyramid& p, VkDescriptorSetLayout frameLayout) {
  if (p.compute && p.compute->pipeline) return *p.compute;
  p.compute = std::shared_ptr<GpuPyramidCompute>(new GpuPyramidCompute);
  GpuPyramidCompute& c = *p.compute;
  OnFailure undo{[&] { releaseCompute(ctx, c); }};
  {
    const DescriptorLayoutBuilder atlasBindings = prefilterSetBindings();
    c.atlasLayout = atlasBindings.build(ctx);
    VkDescriptorSetLayout sets[2] = {frameLayout, c.atlasLayout};
    VkPushConstantRange push{VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(gpu::PrefilterParams)};
    c.layout = createPipelineLayout(ctx, sets, 2, push);
    Owned module{createShaderModule(ctx, spv_prefilter_comp, sizeof(spv_prefilter_comp)),
                 [&ctx](VkShaderModule m) { vkDestroyShaderModule(ctx.device, m, nullptr); }};
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {
        VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO, nullptr, 0, VK_SHADER_STAGE_COMPUTE_BIT, *module, "main"};
    ci.layout = c.layout;
    VK_CHECK(vkCreateComputePipelines(ctx.device, VK_NULL_HANDLE, 1, &ci, nullptr, &c.pipeline));
    c.pool = createDescriptorPool(ctx, atlasBindings, 1);
    allocateDescriptorSets(ctx, c.pool, c.atlasLayout, 1, &c.atlasSet);
  }
  return c;
}

void bindAtlas(const VulkanContext& ctx, GpuPyramidCompute& c, const Image& atlas) {
  if (c.boundView == atlas.view) return;
  DescriptorWriter{}.storageImage(DE_BINDING_PREFILTER_ATLAS, atlas.view).update(ctx, c.atlasSet);
  c.boundView = atlas.view;
}

VkFormat atlasFormat(const VulkanContext& ctx, bool storage) {
  VkFormatFeatureFlags need = VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT |
                              VK_FORMAT_FEATURE_TRANSFER_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
  if (storage) need |= VK_FORMAT_FEATURE_STORAGE_IMAGE_BIT;
  return formatSupports(ctx, VK_FORMAT_R32G32B32A32_SFLOAT, need) ? VK_FORMAT_R32G32B32A32_SFLOAT
                                                                  : VK_FORMAT_R16G16B16A16_SFLOAT;
}

// Copies RGBA float texels into `rect` of the atlas, converting to half if the atlas is.
void uploadRect(const VulkanContext& ctx, const Image& atlas, const AtlasRect& rect, const std::vector<float>& rgba) {
  const bool half = atlas.format == VK_FORMAT_R16G16B16A16_SFLOAT;
  const VkDeviceSize bytes = VkDeviceSize(rgba.size()) * (half ? 2 : 4);
  Owned staging{createBuffer(ctx, bytes, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, MemoryKind::HostVisible),
                [&ctx](Buffer& b) { destroyBuffer(ctx, b); }};
  {
    if (half) {
      uint16_t* h = static_cast<uint16_t*>(staging->mapped);
      for (size_t i = 0; i < rgba.size(); ++i) h[i] = floatToHalf(rgba[i]);
    } else {
      std::memcpy(staging->mapped, rgba.data(), size_t(bytes));
    }
    submitNow(ctx, [&](VkCommandBuffer cmd) {
      transitionImage(cmd, atlas, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
      VkBufferImageCopy copy{};
      copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
      copy.imageOffset = {int32_t(rect.x), int32_t(rect.y), 0};
      copy.imageExtent = {rect.width, rect.height, 1};
      vkCmdCopyBufferToImage(cmd, staging->buffer, atlas.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, 1, &copy);
      transitionImage(cmd, atlas, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    });
  }
}

double texelBytes(const GpuPyramid& p) { return p.atlas.format == VK_FORMAT_R16G16B16A16_SFLOAT ? 8.0 : 16.0; }

PyramidGrid gridOf(const GpuPyramid& p, double t) {
  std::vector<std::pair<double, PyramidGrid>>& cache = p.work->grids;
  for (const auto& [at, g] : cache)
    if (at == t) return g;
  const EnvLevel& top = p.env->levels[0];
  cache.push_back({t, pyramidGridFor(t, top.width, top.height, p.quality)});
  return cache.back().second;
}

// How far t is from what the last request shows (the range is built nearest first).
double distanceToNeeds(const GpuPyramid& p, double t) {
  double d = p.needs.values.empty() && p.needs.textured.empty() ? t : 2.0;
  for (double v : p.needs.values) d = std::min(d, std::abs(t - v));
  if (!p.needs.textured.empty()) d = std::min(d, std::max({0.0, p.needs.textured.lo - t, t - p.needs.textured.hi}));
  return d;
}

// The levels the atlas holds a place for: every wanted level, then the range's levels nearest the request
// first (a wider cone first where two are as near: it is the cheaper), while the table and kMaxAtlasBytes
// allow. The range's levels beyond that are left out (those t then fall back as before the range).
std::vector<double> residentSet(const GpuPyramid& p) {
  std::vector<double> set = p.wanted;
  if (!p.rangeWanted || !p.rangeResolved) return set;
  std::vector<double> order;
  for (double t : p.range)
    if (!contains(set, t)) order.push_back(t);
  std::stable_sort(order.begin(), order.end(), [&](double a, double b) {
    const double da = distanceToNeeds(p, a), db = distanceToNeeds(p, b);
    return da != db ? da < db : a > b;
  });
  auto bytesOf = [&](double t) {
    const AtlasRect r = levelRectSize(gridOf(p, t));
    return double(r.width) * r.height * texelBytes(p);
  };
  double bytes = double(p.envRect.width) * p.envRect.height * texelBytes(p);
  for (double t : set) bytes += bytesOf(t);
  for (double t : order) {
    const double b = bytesOf(t);
    if (set.size() >= kMaxLevels || bytes + b > kMaxAtlasBytes) break;
    set.push_back(t);
    bytes += b;
  }
  return set;
}

// A level of the resident set has no place in the atlas yet (or there is no atlas).
bool needsRepack(const GpuPyramid& p) {
  if (!p.atlas.image) return true;
  for (double t : residentSet(p))
    if (findLevel(p, t) < 0) return true;
  return false;
}

// What a new atlas holds: the environment, then `keep` (ready levels are copied, the others get a place).
struct Packing {
  std::vector<GpuPyramidLevel> keep;
  AtlasLayout layout;
};

Packing planPacking(const VulkanContext& ctx, const GpuPyramid& p) {
  const std::vector<double> resident = residentSet(p);
  Packing k;
  for (double t : resident) {
    const int i = findLevel(p, t);
    if (i >= 0 && p.levels[i].ready) {
      k.keep.push_back(p.levels[i]);
    } else {
      GpuPyramidLevel l;  // a place for it, filled when its build is done
      l.t = t;
      l.grid = gridOf(p, t);
      k.keep.push_back(l);
    }
    k.keep.back().lastWanted = p.generation;
  }
  // Then the most recently wanted others while they fit.
  std::vector<GpuPyramidLevel> others;
  for (const GpuPyramidLevel& l : p.levels)
    if (l.ready && !contains(resident, l.t)) others.push_back(l);
  std::sort(others.begin(), others.end(),
            [](const GpuPyramidLevel& a, const GpuPyramidLevel& b) { return a.lastWanted > b.lastWanted; });
  auto bytesOf = [&](const AtlasRect& r) { return double(r.width) * r.height * texelBytes(p); };
  double total = bytesOf(p.envRect);
  for (const GpuPyramidLevel& l : k.keep) total += bytesOf(levelRectSize(l.grid));
  for (const GpuPyramidLevel& l : others) {
    if (k.keep.size() >= kMaxLevels || total + bytesOf(l.rect) > kMaxAtlasBytes) break;
    k.keep.push_back(l);
    total += bytesOf(l.rect);
  }
  if (k.keep.size() > kMaxLevels) k.keep.resize(kMaxLevels);  // more wanted than the table holds
  const uint32_t maxDim = ctx.properties.limits.maxImageDimension2D;
  for (;;) {
    std::vector<AtlasRect> sizes = {environmentRectSize(int(p.envRect.width) - 2, int(p.envRect.height) - 2)};
    for (const GpuPyramidLevel& l : k.keep) sizes.push_back(levelRectSize(l.grid));
    k.layout = packAtlas(sizes, maxDim);
    if (k.layout.width <= maxDim && k.layout.height <= maxDim) return k;
    // Too large for the device: drop the last level that was not asked for, else refuse.
    auto extra = std::find_if(k.keep.rbegin(), k.keep.rend(),
                              [&](const GpuPyramidLevel& l) { return !contains(p.wanted, l.t); });
    if (extra == k.keep.rend())
      throw InputError{"the roughness pyramid's atlas (" + std::to_string(k.layout.width) + "x" +
                       std::to_string(k.layout.height) + ") is larger than this device's maxImageDimension2D (" +
                       std::to_string(maxDim) + "); use a smaller environment"};
    k.keep.erase(std::next(extra).base());
  }
}

// A new atlas for the environment and the resident set (rects of the ready levels copied on the GPU).
// Waits for the device (frames may read the old atlas). A prefilter.comp level in progress starts again.
void repack(const VulkanContext& ctx, GpuPyramid& p) {
  Packing k = planPacking(ctx, p);
  const AtlasLayout& layout = k.layout;
  vkDeviceWaitIdle(ctx.device);
  Image next =
      createImage(ctx, {p.atlas.format, layout.width, layout.height, 1, 1,
                        VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                            (p.builder == PyramidBuilder::Gpu ? VkImageUsageFlags(VK_IMAGE_USAGE_STORAGE_BIT) : 0u)});
  {
    OnFailure undo{[&] { destroyImage(ctx, next); }};
    submitNow(ctx, [&](VkCommandBuffer cmd) {
      transitionImage(cmd, next, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
      std::vector<VkImageCopy> copies;
      auto copy = [&](const AtlasRect& from, const AtlasRect& to) {
        VkImageCopy c{};
        c.srcSubresource = c.dstSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
        c.srcOffset = {int32_t(from.x), int32_t(from.y), 0};
        c.dstOffset = {int32_t(to.x), int32_t(to.y), 0};
        c.extent = {from.width, from.height, 1};
        copies.push_back(c);
      };
      if (p.atlas.image) copy(p.envRect, layout.rects[0]);
      for (size_t i = 0; i < k.keep.size(); ++i)
        if (k.keep[i].ready) copy(k.keep[i].rect, layout.rects[i + 1]);
      if (!copies.empty()) {
        transitionImage(cmd, p.atlas, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL);
        vkCmdCopyImage(cmd, p.atlas.image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, next.image,
                       VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, uint32_t(copies.size()), copies.data());
      }
      transitionImage(cmd, next, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    });
  }
  const bool fresh = !p.atlas.image;
  destroyImage(ctx, p.atlas);
  p.atlas = next;
  p.envRect = layout.rects[0];
  for (size_t i = 0; i < k.keep.size(); ++i) k.keep[i].rect = layout.rects[i + 1];
  p.levels = std::move(k.keep);
  p.work->gpuT = -1.0;  // its rows were not copied
  if (fresh) uploadRect(ctx, p.atlas, p.envRect, environmentTexels(p.env->levels.at(0)));
  ++p.tableVersion;
}

void finishLevel(GpuPyramid& p, GpuPyramidLevel& l, double ms) {
  l.ready = true;
  l.buildMs = ms;
  p.built.push_back({l.t, l.grid, l.builtBy, ms});
  ++p.tableVersion;
}

// The next level to build: a wanted one first, then the range's in residentSet's order; < 0: none.
double nextToBuild(const GpuPyramid& p, bool rangeToo) {
  for (double t : p.wanted)
    if (!isReady(p, t)) return t;
  if (!rangeToo) return -1.0;
  for (double t : residentSet(p))
    if (!isReady(p, t)) return t;
  return -1.0;
}

// A CPU-built level into its place (repacking first if it has none), ready for the shader.
void placeLevel(const VulkanContext& ctx, GpuPyramid& p, PyramidLevelData d, bool& atlasChanged) {
  if (findLevel(p, d.t) < 0 || needsRepack(p)) {
    repack(ctx, p);
    atlasChanged = true;
  }
  const int i = findLevel(p, d.t);
  if (i < 0 || p.levels[i].ready) return;  // no longer held (the table is full of wanted levels)
  GpuPyramidLevel& l = p.levels[i];
  l.grid = d.grid;
  l.builtBy = PyramidBuilder::Cpu;
  l.interpolationMse = d.interpolationMse;
  l.correctionVariance = d.correctionVariance;
  uploadRect(ctx, p.atlas, l.rect, levelTexels(d));
  finishLevel(p, l, d.buildMs);
}

// prefilterRingNodes for every node row of a level (rotation about +Y leaves the counts alone), in a
// buffer bound to prefilter.comp: the CPU's counts are the GPU's, whatever float rounds.
void writeRingNodes(const VulkanContext& ctx, GpuPyramidCompute& c, const GpuPyramid& p, const GpuPyramidLevel& l,
                    uint32_t rings) {
  const EnvLevel& top = p.env->levels[0];
  std::vector<uint32_t> counts(size_t(l.grid.height + 1) * rings);
  for (uint32_t i = 0; i <= l.grid.height; ++i) {
    const shading::Frame f = shading::nodeFrame(glm::dvec2(0.0, double(i) / l.grid.height));
    for (uint32_t m = 0; m < rings; ++m) {
      const double a = shading::prefilterRingAngle(l.t, m, rings);
      counts[size_t(i) * rings + m] =
          shading::prefilterRingNodes(f, std::sin(a), std::cos(a), top.width, top.height, p.quality.density);
    }
  }
  destroyBuffer(ctx, c.ringNodes);
  c.ringNodes = createBuffer(ctx, counts.size() * 4, VK_BUFFER_USAGE_STORAGE_BUFFER_BIT, MemoryKind::HostVisible);
  std::memcpy(c.ringNodes.mapped, counts.data(), counts.size() * 4);
  DescriptorWriter{}
      .buffer(DE_BINDING_PREFILTER_RING_NODES, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, c.ringNodes.buffer, 0, VK_WHOLE_SIZE)
      .update(ctx, c.atlasSet);
}

// Rows of one GPU band: about 2^20 environment lookups (milliseconds on lavapipe, less on a GPU).
uint32_t bandRows(const GpuPyramid& p, const GpuPyramidLevel& l) {
  const EnvLevel& top = p.env->levels[0];
  const double perNode =
      std::max(1.0, DE_PI * std::pow(shading::coneHalfAngle(l.t) * top.height * p.quality.density / DE_PI, 2.0));
  const double perRow = perNode * (l.grid.width + 3);
  uint32_t rows = uint32_t(std::clamp(double(1 << 20) / perRow, 1.0, double(l.grid.height + 3)));
  return std::max(1u, rows);
}

// ---- the worker's tasks ------------------------------------------------------------------------------

// Nice 10: the frames' threads (lavapipe's, the window's) come first, but unlike SCHED_IDLE, which runs only
// on a core nothing else wants, another program's load cannot starve the build (a compile beside the viewer
// would stop it for good). The frame loop leaves the cores to it between still frames while it builds.
// Only ever lowers the priority, which needs no privilege; the build's own threads inherit it.
void lowPriority() { setpriority(PRIO_PROCESS, 0, 10); }

struct TaskInput {
  TaskKind kind = TaskKind::Spectra;
  std::shared_ptr<const Environment> env;
  std::shared_ptr<const PyramidSpectra> spectra;
  PyramidQuality quality;
  double t = 0.0;
  RoughnessDistribution distribution;
};

// One task, on whichever thread runs it; `cancel` (may be null) stops a level between slices.
TaskResult runTask(const TaskInput& in, const std::atomic<bool>* cancel) {
  TaskResult r;
  const Environment& env = *in.env;
  switch (in.kind) {
    case TaskKind::Spectra: r.spectra = makePyramidSpectra(env); break;
    case TaskKind::TexturePlan: r.levels = levelsForDistribution(env, in.distribution, in.quality); break;
    case TaskKind::RangePlan: r.levels = levelsForDistribution(env, everyRoughness(), in.quality); break;
    case TaskKind::Level: {
      const EnvLevel& top = env.levels[0];
      CpuLevelBuild b(in.spectra, in.t, pyramidGridFor(in.t, top.width, top.height, in.quality), in.quality.density);
      while (!b.step(cancel ? kWorkerSliceMs : -1.0))
        if (cancel && cancel->load()) return r;
      r.level = b.take();
      break;
    }
  }
  return r;
}

TaskInput inputFor(const GpuPyramid& p, TaskKind kind, double t) {
  return TaskInput{kind, p.env, p.work->spectra, p.quality, t, p.needs.textured};
}

// Starts `kind` on a thread of its own at low priority: it gets the cores the frames leave.
void startTask(GpuPyramid& p, TaskKind kind, double t) {
  PyramidTask task;
  task.kind = kind;
  task.t = t;
  task.distribution = p.needs.textured;
  task.cancel = std::make_shared<std::atomic<bool>>(false);
  const TaskInput in = inputFor(p, kind, t);
  task.result = std::async(std::launch::async, [in, cancel = task.cancel, wake = p.onBackgroundDone] {
    lowPriority();
    struct WakeOnExit {
      const std::function<void()>& f;
      ~WakeOnExit() {
        if (f) f();
      }
    } wakeOnExit{wake};
    return runTask(in, cancel.get());
  });
  p.work->task = std::move(task);
}

// The texture plan's answer: `wanted` resolved from the cache.
void resolveFromCache(GpuPyramid& p) {
  PyramidNeeds needs = p.needs;
  p.resolved = false;
  p.needs = PyramidNeeds{};
  requestGpuPyramid(p, needs);
}

// What a finished task gave, into the pyramid (levels no longer wanted are dropped).
void applyTask(const VulkanContext& ctx, GpuPyramid& p, PyramidTask& task, bool& atlasChanged) {
  GpuPyramidWork& w = *p.work;
  TaskResult r = task.result.get();  // rethrows what the task threw
  switch (task.kind) {
    case TaskKind::Spectra: w.spectra = std::move(r.spectra); break;
    case TaskKind::TexturePlan:
      w.cachedDistribution = task.distribution;
      w.cachedLevels = std::move(r.levels);
      if (!p.resolved && p.needs.textured == task.distribution) resolveFromCache(p);
      break;
    case TaskKind::RangePlan:
      p.range = std::move(r.levels);
      p.rangeResolved = true;
      break;
    case TaskKind::Level:
      if (r.level && contains(residentSet(p), r.level->t)) placeLevel(ctx, p, std::move(*r.level), atlasChanged);
      break;
  }
}

// Takes the worker's task if it is done (or waits for it); cancels a level no longer held, and a level of
// the range while a level asked for waits (the scene's t before the rest: it starts within a slice).
void collectTask(const VulkanContext& ctx, GpuPyramid& p, bool wait, bool& atlasChanged) {
  GpuPyramidWork& w = *p.work;
  if (!w.task) return;
  if (w.task->kind == TaskKind::Level && !contains(residentSet(p), w.task->t)) w.task->cancel->store(true);
  if (w.task->kind == TaskKind::Level && !contains(p.wanted, w.task->t) && p.resolved && nextToBuild(p, false) >= 0.0)
    w.task->cancel->store(true);
  if (!wait && w.task->result.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  PyramidTask task = std::move(*w.task);
  w.task.reset();
  applyTask(ctx, p, task, atlasChanged);
}

// The worker's next task, if it is free: the texture plan, the spectra, a level, the range's plan.
void scheduleTask(GpuPyramid& p) {
  GpuPyramidWork& w = *p.work;
  if (w.task) return;
  if (!p.resolved) return startTask(p, TaskKind::TexturePlan, 0.0);
  const double t = p.builder == PyramidBuilder::Cpu ? nextToBuild(p, true) : -1.0;
  if (t >= 0.0) return startTask(p, w.spectra ? TaskKind::Level : TaskKind::Spectra, t);
  if (p.rangeWanted && !p.rangeResolved && nextToBuild(p, false) < 0) startTask(p, TaskKind::RangePlan, 0.0);
}

// ---- prefilter.comp (the GPU builder) --------------------------------------------------------------------

// One band of rows of the level in progress, starting the next level to build first; false: nothing to do.
bool gpuBand(const VulkanContext& ctx, GpuPyramid& p, VkDescriptorSetLayout frameLayout, VkDescriptorSet frameSet,
             bool rangeToo, bool& atlasChanged) {
  GpuPyramidWork& w = *p.work;
  if (w.gpuT >= 0.0 && findLevel(p, w.gpuT) < 0) w.gpuT = -1.0;  // dropped
  if (w.gpuT < 0.0) {
    const double t = nextToBuild(p, rangeToo);
    if (t < 0.0) return false;
    if (findLevel(p, t) < 0) {
      repack(ctx, p);
      atlasChanged = true;
    }
    GpuPyramidLevel& l = p.levels[findLevel(p, t)];
    l.builtBy = PyramidBuilder::Gpu;
    w.gpuT = t;
    w.gpuRow = 0;
    w.gpuMs = 0.0;
    w.gpuRings = shading::prefilterRings(t, p.env->levels[0].height, p.quality.density);
    writeRingNodes(ctx, computeFor(ctx, p, frameLayout), p, l, w.gpuRings);
  }
  GpuPyramidLevel& l = p.levels[findLevel(p, w.gpuT)];
  GpuPyramidCompute& c = computeFor(ctx, p, frameLayout);
  bindAtlas(ctx, c, p.atlas);
  const uint32_t total = l.grid.height + 3;
  const uint32_t rows = std::min(bandRows(p, l), total - w.gpuRow);
  const auto t0 = Clock::now();
  submitNow(ctx, [&](VkCommandBuffer cmd) {
    transitionImage(cmd, p.atlas, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_GENERAL);
    vkCmdBindPipeline(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, c.pipeline);
    VkDescriptorSet sets[2] = {frameSet, c.atlasSet};
    vkCmdBindDescriptorSets(cmd, VK_PIPELINE_BIND_POINT_COMPUTE, c.layout, 0, 2, sets, 0, nullptr);
    gpu::PrefilterParams pp{};
    pp.rect = glm::vec4(float(l.rect.x + 1), float(l.rect.y + 1), float(l.grid.width), float(l.grid.height));
    pp.kernel = glm::vec4(float(l.t), float(p.quality.density), float(w.gpuRow), float(w.gpuRings));
    pp.source = glm::vec4(float(p.env->levels[0].width), float(p.env->levels[0].height), 0.0f, 0.0f);
    vkCmdPushConstants(cmd, c.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, sizeof(pp), &pp);
    vkCmdDispatch(cmd, (l.grid.width + 3 + 7) / 8, (rows + 7) / 8, 1);
    transitionImage(cmd, p.atlas, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  });
  w.gpuMs += msSince(t0);
  w.gpuRow += rows;
  if (w.gpuRow >= total) {
    finishLevel(p, l, w.gpuMs);
    w.gpuT = -1.0;
  }
  return true;
}

// budgetMs < 0: every wanted level now, on this thread.
bool buildWantedNow(const VulkanContext& ctx, GpuPyramid& p, VkDescriptorSetLayout frameLayout,
                    VkDescriptorSet frameSet) {
  GpuPyramidWork& w = *p.work;
  bool atlasChanged = false;
  collectTask(ctx, p, true, atlasChanged);
  if (!p.resolved) {
    TaskResult r = runTask(inputFor(p, TaskKind::TexturePlan, 0.0), nullptr);
    w.cachedDistribution = p.needs.textured;
    w.cachedLevels = std::move(r.levels);
    resolveFromCache(p);
  }
  if (needsRepack(p)) {
    repack(ctx, p);
    atlasChanged = true;
  }
  if (p.builder == PyramidBuilder::Gpu) {
    while (gpuBand(ctx, p, frameLayout, frameSet, false, atlasChanged)) {}
    return atlasChanged;
  }
  for (double t; (t = nextToBuild(p, false)) >= 0.0;) {
    if (!w.spectra) w.spectra = runTask(inputFor(p, TaskKind::Spectra, t), nullptr).spectra;
    TaskResult r = runTask(inputFor(p, TaskKind::Level, t), nullptr);
    placeLevel(ctx, p, std::move(*r.level), atlasChanged);
  }
  return atlasChanged;
}

}  // namespace

GpuPyramid createGpuPyramid(const VulkanContext& ctx, std::shared_ptr<const Environment> env,
                            const PyramidQuality& quality) {
  GpuPyramid p;
  p.env = std::move(env);
  p.quality = quality;
  p.builder = quality.builder;
  if (p.builder == PyramidBuilder::Auto)
    p.builder = ctx.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? PyramidBuilder::Cpu : PyramidBuilder::Gpu;
  p.atlas.format = atlasFormat(ctx, p.builder == PyramidBuilder::Gpu);
  p.envRect = environmentRectSize(p.env->levels.at(0).width, p.env->levels.at(0).height);
  SamplerDesc sd;
  sd.mipmap = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sd.u = sd.v = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sd.maxLod = 0.0f;
  p.sampler = createSampler(ctx, sd);
  p.work = std::make_shared<GpuPyramidWork>();
  return p;
}

void destroyGpuPyramid(const VulkanContext& ctx, GpuPyramid& p) {
  p.work.reset();  // waits for the worker's task (cancelled)
  if (p.compute) releaseCompute(ctx, *p.compute);
  if (p.sampler) vkDestroySampler(ctx.device, p.sampler, nullptr);
  destroyImage(ctx, p.atlas);
  p = GpuPyramid{};
}

void requestGpuPyramid(GpuPyramid& p, const PyramidNeeds& needs) {
  if (p.resolved && needs == p.needs) return;
  p.needs = needs;
  p.resolved = false;
  ++p.generation;
  // What is known now; the textured distribution's levels come with a later step.
  p.wanted = needs.values;
  if (needs.textured.empty() || needs.textured == p.work->cachedDistribution) {
    if (!needs.textured.empty())
      p.wanted.insert(p.wanted.end(), p.work->cachedLevels.begin(), p.work->cachedLevels.end());
    p.resolved = true;
  }
  for (double& t : p.wanted) t = double(float(t));
  std::sort(p.wanted.begin(), p.wanted.end());
  p.wanted.erase(std::unique(p.wanted.begin(), p.wanted.end()), p.wanted.end());
  if (p.wanted.size() > kMaxLevels) p.wanted.resize(kMaxLevels);
  for (GpuPyramidLevel& l : p.levels)
    if (contains(p.wanted, l.t)) l.lastWanted = p.generation;
}

void requestGpuPyramidRange(GpuPyramid& p, bool wanted) { p.rangeWanted = wanted; }

bool stepGpuPyramid(const VulkanContext& ctx, GpuPyramid& p, VkDescriptorSetLayout frameLayout,
                    VkDescriptorSet frameSet, double budgetMs) {
  if (budgetMs < 0.0) return buildWantedNow(ctx, p, frameLayout, frameSet);
  const auto start = Clock::now();
  bool atlasChanged = false;
  collectTask(ctx, p, false, atlasChanged);
  if ((p.resolved || !p.atlas.image) && needsRepack(p)) {
    repack(ctx, p);
    atlasChanged = true;
  }
  scheduleTask(p);
  if (p.builder == PyramidBuilder::Gpu && p.resolved)
    while (msSince(start) < budgetMs && gpuBand(ctx, p, frameLayout, frameSet, true, atlasChanged)) {}
  return atlasChanged;
}

bool gpuPyramidBusy(const GpuPyramid& p) {
  if (!p.env) return false;
  if (p.work->task || !p.resolved || p.work->gpuT >= 0.0) return true;
  if (p.rangeWanted && !p.rangeResolved) return true;
  return nextToBuild(p, true) >= 0.0 || needsRepack(p);
}

bool gpuPyramidCovers(const GpuPyramid& p, const PyramidNeeds& needs) {
  if (!p.atlas.image) return false;
  std::vector<double> ready = {0.0};  // level 0: the environment
  for (const GpuPyramidLevel& l : p.levels)
    if (l.ready) ready.push_back(l.t);
  std::sort(ready.begin(), ready.end());
  // [lo, hi] is covered when a built level is at it, or the built levels around it have no level of the
  // range between them (the range's spacing bounds the interpolation error).
  auto covered = [&](double lo, double hi) {
    lo = double(float(lo)), hi = double(float(hi));
    auto above = std::lower_bound(ready.begin(), ready.end(), hi);
    if (above == ready.end()) return false;
    const double b = *above, a = *(std::upper_bound(ready.begin(), ready.end(), lo) - 1);
    if (lo == hi && (a == lo || b == lo)) return true;
    if (!p.rangeWanted || !p.rangeResolved) return false;
    for (double t : p.range)
      if (t > a && t < b && !isReady(p, t)) return false;
    return true;
  };
  for (double v : needs.values)
    if (!covered(v, v)) return false;
  if (needs.textured.empty()) return true;
  if (p.resolved && needs == p.needs && gpuPyramidReady(p)) return true;  // the texture's own levels
  return covered(needs.textured.lo, needs.textured.hi);
}

bool gpuPyramidReady(const GpuPyramid& p) {
  if (!p.resolved || !p.atlas.image) return false;
  for (double t : p.wanted) {
    int i = findLevel(p, t);
    if (i < 0 || !p.levels[i].ready) return false;
  }
  return true;
}

bool gpuPyramidUsable(const GpuPyramid& p) {
  if (!p.atlas.image) return false;
  double top = 0.0;
  for (const GpuPyramidLevel& l : p.levels)
    if (l.ready) top = std::max(top, l.t);
  double highest = p.needs.values.empty() ? 0.0 : p.needs.values.back();
  if (!p.needs.textured.empty()) highest = std::max(highest, p.needs.textured.hi);
  return highest <= top;
}

gpu::PyramidParams gpuPyramidParams(const GpuPyramid& p) {
  gpu::PyramidParams q{};
  if (!p.atlas.image) return q;
  std::vector<const GpuPyramidLevel*> ready;
  for (const GpuPyramidLevel& l : p.levels)
    if (l.ready) ready.push_back(&l);
  std::sort(ready.begin(), ready.end(), [](const GpuPyramidLevel* a, const GpuPyramidLevel* b) { return a->t < b->t; });
  q.info = glm::vec4(float(ready.size() + 1), float(p.atlas.width), float(p.atlas.height), 0.0f);
  // Rects in normalised atlas coordinates (computed in double, so the shader saves a division per lookup):
  // level 0 is texel-centred (u = 0 at its first texel's left edge), a level k >= 1 has node (0, 0) at the
  // centre of the texel after its margin.
  const double aw = double(p.atlas.width), ah = double(p.atlas.height);
  auto rect = [&](double x, double y, double w, double h) {
    return glm::vec4(float(x / aw), float(y / ah), float(w / aw), float(h / ah));
  };
  const EnvLevel& top = p.env->levels[0];
  q.rect[0] = rect(p.envRect.x + 1.0, p.envRect.y + 1.0, top.width, top.height);
  q.level[0] = glm::vec4(0.0f, float(top.width), float(top.height), 0.0f);
  q.node[0] = glm::vec4(float(p.envRect.x + 1), float(p.envRect.y + 1), 0.0f, 0.0f);
  for (size_t k = 0; k < ready.size(); ++k) {
    const GpuPyramidLevel& l = *ready[k];
    q.rect[k + 1] = rect(l.rect.x + 1.5, l.rect.y + 1.5, l.grid.width, l.grid.height);
    q.level[k + 1] = glm::vec4(float(l.t), float(l.grid.width), float(l.grid.height), 0.0f);
    q.node[k + 1] = glm::vec4(float(l.rect.x + 1), float(l.rect.y + 1), 0.0f, 0.0f);
  }
  return q;
}

VkDeviceSize gpuPyramidBytes(const GpuPyramid& p) { return p.atlas.bytes; }

double gpuPyramidFirstFrameSamples(const GpuPyramid& p) {
  double worth = 1.0;
  for (double t : p.wanted) {
    const int i = findLevel(p, t);
    if (i < 0 || !p.levels[i].ready) continue;
    const GpuPyramidLevel& l = p.levels[i];
    // sigma^2 / D^2 samples minimise the mean's error at every frame count; 4x that keeps it below the
    // first frame's even when the variance is 8x the estimate (a sun the probes' samples rarely hit;
    // docs/performance.md).
    const double w = l.interpolationMse > 0.0 ? 4.0 * l.correctionVariance / l.interpolationMse : 1e4;
    worth = std::max(worth, std::min(w, 1e7));
  }
  return worth;
}

bool gpuPyramidErrorEstimate(const GpuPyramid& p, double& rms, double& variance) {
  rms = variance = 0.0;
  for (double t : p.wanted) {
    const int i = findLevel(p, t);
    if (i < 0 || !p.levels[i].ready || !(p.levels[i].interpolationMse > 0.0)) return false;
    rms = std::max(rms, std::sqrt(p.levels[i].interpolationMse));
    variance = std::max(variance, p.levels[i].correctionVariance);
  }
  return true;
}

std::string describeGpuPyramid(const GpuPyramid& p) {
  std::string s;
  for (double t : p.wanted) {
    int i = findLevel(p, t);
    char buf[160];
    if (i < 0 || !p.levels[i].ready) {
      std::snprintf(buf, sizeof buf, "t=%g (not built)", t);
    } else {
      const GpuPyramidLevel& l = p.levels[i];
      char err[48] = "";
      if (l.interpolationMse > 0.0)
        std::snprintf(err, sizeof err, ", ~%.1f dB", -10.0 * std::log10(l.interpolationMse));
      std::snprintf(buf, sizeof buf, "t=%g %ux%u nodes (%.1f k texels%s) %.1f ms %s", t, l.grid.width,
                    l.grid.height + 1, double(l.rect.width) * l.rect.height / 1000.0, err, l.buildMs,
                    l.builtBy == PyramidBuilder::Gpu ? "gpu" : "cpu");
    }
    if (!s.empty()) s += "; ";
    s += buf;
  }
  return s.empty() ? "no levels (t = 0 is the environment itself)" : s;
}

PyramidLevelData readbackPyramidLevel(const VulkanContext& ctx, const GpuPyramid& p, double t) {
  const int i = findLevel(p, double(float(t)));
  if (i < 0 || !p.levels[i].ready)
    throw std::invalid_argument("readbackPyramidLevel: no level at t = " + std::to_string(t));
  const GpuPyramidLevel& l = p.levels[i];
  std::vector<float> rgba =
      readbackImage(ctx, p.atlas, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
                    {int32_t(l.rect.x + 1), int32_t(l.rect.y + 1)}, {l.grid.width, l.grid.height + 1});
  PyramidLevelData d;
  d.t = l.t;
  d.grid = l.grid;
  d.buildMs = l.buildMs;
  d.rgb.resize(size_t(l.grid.nodes()) * 3);
  for (size_t k = 0; k < size_t(l.grid.nodes()); ++k)
    for (int c = 0; c < 3; ++c) d.rgb[3 * k + c] = rgba[4 * k + c];
  return d;
}

}  // namespace diffenv
