// gpu.cpp — timed frames with warm-up, device memory in use, and running means read back at checkpoints.
#include "app/bench/gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "app/bench/bench.h"
#include "shading_params.h"

namespace diffenv {

namespace {

double processCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

}  // namespace

FrameTiming timeFrames(Renderer& r, const FrameInputs& in, uint32_t warmup, uint32_t minFrames, uint32_t maxFrames,
                       double budgetMs) {
  std::vector<double> warm = renderFrames(r, in, std::max(1u, warmup));
  double estimate = medianOf(warm);
  uint32_t n = std::max(1u, minFrames);
  if (budgetMs > 0 && estimate > 0) n = std::max(n, uint32_t(std::ceil(budgetMs / estimate)));
  n = std::min(n, std::max(std::max(1u, minFrames), maxFrames));
  FrameTiming t;
  double c0 = processCpuMs();
  auto t0 = std::chrono::steady_clock::now();
  t.ms = renderFrames(r, in, n);
  auto t1 = std::chrono::steady_clock::now();
  t.cpuMsPerFrame = (processCpuMs() - c0) / double(n);
  t.wallMsPerFrame = std::chrono::duration<double, std::milli>(t1 - t0).count() / double(n);
  return t;
}

uint64_t frameMemoryBytes(const Renderer& r, uint32_t method) {
  uint64_t b = r.target.color.bytes + r.target.depth.bytes + r.env.image.bytes + r.scene.bytes + r.frameUbo.size +
               r.pyramidUbo.size + r.white.bytes + r.noPyramid.bytes;
  if (method == DE_METHOD_PREFILTERED) b += gpuPyramidBytes(r.pyramid);
  return b;
}

std::vector<ImageRGBA> accumulateCheckpoints(Renderer& r, const FrameInputs& in,
                                             const std::vector<uint32_t>& checkpoints) {
  updateFrameParams(r, in);
  std::vector<ImageRGBA> out;
  uint32_t done = 0;
  bool restart = true;
  for (uint32_t target : checkpoints) {
    while (done < std::max(1u, target)) {
      uint32_t batch = std::min(std::max(1u, target) - done, 64u);
      submitNow(*r.ctx, [&](VkCommandBuffer cmd) {
        for (uint32_t i = 0; i < batch; ++i) {
          recordFrame(r, cmd, restart);
          restart = false;
        }
      });
      done += batch;
    }
    out.push_back(readbackTarget(r));
  }
  return out;
}

void ensureTargetSize(Renderer& r, uint32_t width, uint32_t height) {
  if (r.target.width != width || r.target.height != height) resizeTarget(r, width, height);
}

}  // namespace diffenv
