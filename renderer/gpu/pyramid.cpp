// pyramid.cpp — the pyramid's atlas, its requests and its builds: CPU (FFT, uploaded) or GPU (prefilter.comp).
#include "renderer/gpu/pyramid.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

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

struct GpuPyramidWork {
  std::shared_ptr<const PyramidSpectra> spectra;  // the environment's rows along u, for CPU builds
  std::unique_ptr<CpuLevelBuild> cpu;
  double cpuT = 0.0;
  PyramidGrid cpuGrid;
  int gpuLevel = -1;  // index in levels of the level prefilter.comp is writing
  uint32_t gpuRow = 0;
  uint32_t gpuRings = 0;
  double gpuMs = 0.0;
  RoughnessDistribution cachedDistribution;  // levelsForDistribution's last answer
  std::vector<double> cachedLevels;
};

namespace {

constexpr uint32_t kMaxLevels = DE_PYRAMID_MAX_LEVELS - 1;  // level 0 is the environment
constexpr double kMaxAtlasBytes = 256.0 * 1048576.0;        // levels not asked for are dropped beyond this

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

bool isWanted(const GpuPyramid& p, double t) {
  return std::find(p.wanted.begin(), p.wanted.end(), t) != p.wanted.end();
}

int findLevel(const GpuPyramid& p, double t) {
  for (size_t i = 0; i < p.levels.size(); ++i)
    if (p.levels[i].t == t) return int(i);
  return -1;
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

// A new atlas for the environment, the resident levels worth keeping and `extra` (not ready yet, last in
// p.levels): old rects copied on the GPU. Waits for the device (frames may read the old atlas).
void repack(const VulkanContext& ctx, GpuPyramid& p, const GpuPyramidLevel* extra) {
  // Keep: every wanted level, then the most recently wanted others while they fit.
  std::vector<GpuPyramidLevel> keep;
  for (const GpuPyramidLevel& l : p.levels)
    if (l.ready && isWanted(p, l.t)) keep.push_back(l);
  std::vector<GpuPyramidLevel> others;
  for (const GpuPyramidLevel& l : p.levels)
    if (l.ready && !isWanted(p, l.t)) others.push_back(l);
  std::sort(others.begin(), others.end(),
            [](const GpuPyramidLevel& a, const GpuPyramidLevel& b) { return a.lastWanted > b.lastWanted; });
  const double texelBytes = p.atlas.format == VK_FORMAT_R16G16B16A16_SFLOAT ? 8.0 : 16.0;
  auto bytesOf = [&](const AtlasRect& r) { return double(r.width) * r.height * texelBytes; };
  double total = bytesOf(p.envRect) + (extra ? bytesOf(levelRectSize(extra->grid)) : 0.0);
  for (const GpuPyramidLevel& l : keep) total += bytesOf(l.rect);
  for (const GpuPyramidLevel& l : others) {
    if (keep.size() + (extra ? 1 : 0) >= kMaxLevels || total + bytesOf(l.rect) > kMaxAtlasBytes) break;
    keep.push_back(l);
    total += bytesOf(l.rect);
  }
  while (keep.size() + (extra ? 1 : 0) > kMaxLevels) keep.pop_back();  // more wanted than the table holds
  std::vector<AtlasRect> sizes = {environmentRectSize(int(p.envRect.width) - 2, int(p.envRect.height) - 2)};
  for (const GpuPyramidLevel& l : keep) sizes.push_back(levelRectSize(l.grid));
  if (extra) sizes.push_back(levelRectSize(extra->grid));
  AtlasLayout layout = packAtlas(sizes);
  const uint32_t maxDim = ctx.properties.limits.maxImageDimension2D;
  if (layout.width > maxDim || layout.height > maxDim)
    throw InputError{"the roughness pyramid's atlas (" + std::to_string(layout.width) + "x" +
                     std::to_string(layout.height) + ") is larger than this device's maxImageDimension2D (" +
                     std::to_string(maxDim) + "); use a smaller environment"};

  vkDeviceWaitIdle(ctx.device);
  Image next =
      createImage(ctx, {p.atlas.format, layout.width, layout.height, 1, 1,
                        VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                            (p.builder == PyramidBuilder::Gpu ? VkImageUsageFlags(VK_IMAGE_USAGE_STORAGE_BIT) : 0u)});
  {
    OnFailure undo{[&] { destroyImage(ctx, next); }};
    submitNow(ctx, [&](VkCommandBuffer cmd) {
      transitionImage(cmd, next, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
      VkClearColorValue zero{};
      VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
      vkCmdClearColorImage(cmd, next.image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, &zero, 1, &all);
      transitionImage(cmd, next, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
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
      for (size_t i = 0; i < keep.size(); ++i) copy(keep[i].rect, layout.rects[i + 1]);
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
  for (size_t i = 0; i < keep.size(); ++i) keep[i].rect = layout.rects[i + 1];
  if (extra) {
    keep.push_back(*extra);
    keep.back().rect = layout.rects.back();
  }
  // Levels dropped here lose their place; a GPU build in progress keeps its index only if it is `extra`.
  p.levels = keep;
  if (fresh) uploadRect(ctx, p.atlas, p.envRect, environmentTexels(p.env->levels.at(0)));
  ++p.tableVersion;
}

void finishLevel(GpuPyramid& p, GpuPyramidLevel& l, double ms) {
  l.ready = true;
  l.buildMs = ms;
  p.built.push_back({l.t, l.grid, l.builtBy, ms});
  ++p.tableVersion;
}

// The next wanted level that is not resident, or < 0.
double nextMissing(const GpuPyramid& p) {
  for (double t : p.wanted)
    if (findLevel(p, t) < 0) return t;
  return -1.0;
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

}  // namespace

GpuPyramid createGpuPyramid(const VulkanContext& ctx, const Environment& env, const PyramidQuality& quality) {
  GpuPyramid p;
  p.env = &env;
  p.quality = quality;
  p.builder = quality.builder;
  if (p.builder == PyramidBuilder::Auto)
    p.builder = ctx.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU ? PyramidBuilder::Cpu : PyramidBuilder::Gpu;
  p.atlas.format = atlasFormat(ctx, p.builder == PyramidBuilder::Gpu);
  p.envRect = environmentRectSize(env.levels.at(0).width, env.levels.at(0).height);
  SamplerDesc sd;
  sd.mipmap = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  sd.u = sd.v = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  sd.maxLod = 0.0f;
  p.sampler = createSampler(ctx, sd);
  p.work = std::make_shared<GpuPyramidWork>();
  return p;
}

void destroyGpuPyramid(const VulkanContext& ctx, GpuPyramid& p) {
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
  // What is known now; the textured distribution's levels come with the next step.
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
    if (isWanted(p, l.t)) l.lastWanted = p.generation;
}

bool stepGpuPyramid(const VulkanContext& ctx, GpuPyramid& p, VkDescriptorSetLayout frameLayout,
                    VkDescriptorSet frameSet, double budgetMs) {
  const auto start = Clock::now();
  const bool bounded = budgetMs >= 0.0;
  auto left = [&] { return bounded ? std::max(0.0, budgetMs - msSince(start)) : -1.0; };
  auto out = [&] { return bounded && msSince(start) >= budgetMs; };
  GpuPyramidWork& w = *p.work;
  bool atlasChanged = false;
  if (!p.resolved) {
    w.cachedLevels = levelsForDistribution(*p.env, p.needs.textured, p.quality);
    w.cachedDistribution = p.needs.textured;
    PyramidNeeds needs = p.needs;
    p.resolved = false;
    p.needs = PyramidNeeds{};
    requestGpuPyramid(p, needs);  // now resolved from the cache
  }
  if (!p.atlas.image) {
    repack(ctx, p, nullptr);
    atlasChanged = true;
  }
  while (!out()) {
    if (w.cpu) {
      if (!isWanted(p, w.cpuT)) {
        w.cpu.reset();
        continue;
      }
      if (!w.cpu->step(left())) break;
      PyramidLevelData d = w.cpu->take();
      w.cpu.reset();
      GpuPyramidLevel l;
      l.t = d.t;
      l.grid = d.grid;
      l.builtBy = PyramidBuilder::Cpu;
      l.lastWanted = p.generation;
      repack(ctx, p, &l);
      atlasChanged = true;
      GpuPyramidLevel& placed = p.levels.back();
      placed.interpolationMse = d.interpolationMse;
      placed.correctionVariance = d.correctionVariance;
      uploadRect(ctx, p.atlas, placed.rect, levelTexels(d));
      finishLevel(p, placed, d.buildMs);
      continue;
    }
    if (w.gpuLevel >= 0) {
      if (w.gpuLevel >= int(p.levels.size()) || !isWanted(p, p.levels[w.gpuLevel].t)) {
        if (w.gpuLevel < int(p.levels.size())) p.levels.erase(p.levels.begin() + w.gpuLevel);
        w.gpuLevel = -1;
        continue;
      }
      GpuPyramidLevel& l = p.levels[w.gpuLevel];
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
        w.gpuLevel = -1;
      }
      continue;
    }
    const double t = nextMissing(p);
    if (t < 0.0) break;
    const EnvLevel& top = p.env->levels[0];
    const PyramidGrid grid = pyramidGridFor(t, top.width, top.height, p.quality);
    if (p.builder == PyramidBuilder::Cpu) {
      const auto t0 = Clock::now();
      if (!w.spectra) w.spectra = makePyramidSpectra(*p.env);
      w.cpu = std::make_unique<CpuLevelBuild>(w.spectra, t, grid, p.quality.density);
      w.cpuT = t;
      w.cpuGrid = grid;
      (void)t0;
    } else {
      GpuPyramidLevel l;
      l.t = t;
      l.grid = grid;
      l.builtBy = PyramidBuilder::Gpu;
      l.lastWanted = p.generation;
      repack(ctx, p, &l);
      atlasChanged = true;
      w.gpuLevel = int(p.levels.size()) - 1;
      w.gpuRow = 0;
      w.gpuMs = 0.0;
      w.gpuRings = shading::prefilterRings(t, top.height, p.quality.density);
      writeRingNodes(ctx, computeFor(ctx, p, frameLayout), p, p.levels.back(), w.gpuRings);
    }
  }
  return atlasChanged;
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
