// gpu.h — the bench's measurements on the renderer: timed frames, device memory, accumulation checkpoints.
#pragma once
#include <cstdint>
#include <vector>

#include "renderer/gpu/renderer.h"

namespace diffenv {

struct FrameTiming {
  std::vector<double> ms;  // GPU time of each timed frame
  double wallMsPerFrame = 0;
  double cpuMsPerFrame = 0;  // process CPU time (all threads: lavapipe's rasteriser threads run the frames)
};

// `warmup` untimed frames (at least 1), then max(minFrames, budgetMs / warm-up estimate) frames, at most maxFrames.
FrameTiming timeFrames(Renderer& r, const FrameInputs& in, uint32_t warmup, uint32_t minFrames, uint32_t maxFrames,
                       double budgetMs);

// Device memory a frame of `method` uses: target (colour + depth), environment, scene, uniform buffers and the
// constant images, plus the pyramid for prefiltered.
uint64_t frameMemoryBytes(const Renderer& r, uint32_t method);

// Renders one running mean (restarted) and reads it back after each count in `checkpoints` (increasing, >= 1).
std::vector<ImageRGBA> accumulateCheckpoints(Renderer& r, const FrameInputs& in,
                                             const std::vector<uint32_t>& checkpoints);

// Resizes the target only when its size differs.
void ensureTargetSize(Renderer& r, uint32_t width, uint32_t height);

}  // namespace diffenv
