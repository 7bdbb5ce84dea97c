// error_view.cpp — the reduced grid, its camera, the background reference job and the error figures.
#include "app/viewer/error_view.h"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/cpu/reference.h"

namespace diffenv {

ErrorGrid errorGrid(int targetWidth, int targetHeight, int k) {
  ErrorGrid g;
  g.k = std::max(1, k);
  g.offset = g.k / 2;
  // The last reference pixel's target pixel (w - 1) k + offset must be inside the target.
  g.width = targetWidth > g.offset ? (targetWidth - 1 - g.offset) / g.k + 1 : 0;
  g.height = targetHeight > g.offset ? (targetHeight - 1 - g.offset) / g.k + 1 : 0;
  return g;
}

CameraMatrices gridCamera(const CameraMatrices& full, int targetWidth, int targetHeight, const ErrorGrid& g) {
  // Grid pixel x has NDC (x + 0.5) 2/w - 1; its target pixel X = x k + o has (X + 0.5) 2/W - 1. Both are
  // affine in x, so NDC_full = a NDC_grid + c per axis: one matrix after the projection.
  auto axis = [&](int W, int w, double& a, double& c) {
    a = double(g.k) * w / W;
    c = (double(g.k) * w - g.k + 2.0 * g.offset + 1.0) / W - 1.0;
  };
  double ax, cx, ay, cy;
  axis(targetWidth, std::max(1, g.width), ax, cx);
  axis(targetHeight, std::max(1, g.height), ay, cy);
  glm::dmat4 m(1.0);  // grid NDC -> full NDC
  m[0][0] = ax, m[3][0] = cx, m[1][1] = ay, m[3][1] = cy;
  CameraMatrices c = full;
  c.invViewProj = glm::mat4(glm::dmat4(full.invViewProj) * m);
  c.viewProj = glm::mat4(glm::inverse(m) * glm::dmat4(full.viewProj));
  c.proj = glm::mat4(glm::inverse(m) * glm::dmat4(full.proj));
  return c;
}

int firstGridColumnAt(const ErrorGrid& g, uint32_t x) {
  return std::clamp((int(x) - g.offset + g.k - 1) / g.k, 0, g.width);
}

ImageRGBA sampleGrid(const ImageRGBA& target, const ErrorGrid& g) {
  ImageRGBA out;
  out.width = g.width;
  out.height = g.height;
  out.rgba.assign(size_t(g.width) * g.height * 4, 0.0f);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const int X = std::min(x * g.k + g.offset, target.width - 1), Y = std::min(y * g.k + g.offset, target.height - 1);
      if (X < 0 || Y < 0) continue;
      std::copy_n(&target.rgba[(size_t(Y) * target.width + X) * 4], 4, &out.rgba[(size_t(y) * g.width + x) * 4]);
    }
  return out;
}

int referenceThreads(unsigned hardwareThreads, bool cpuDevice, const char* lpNumThreads) {
  const int hw = int(std::max(1u, hardwareThreads));
  int used = 1;  // the main thread
  if (cpuDevice) {
    used = hw;  // lavapipe's default: a rasteriser thread per core
    if (lpNumThreads && *lpNumThreads) {
      char* end = nullptr;
      const long n = std::strtol(lpNumThreads, &end, 10);
      if (end && !*end && n >= 0 && n <= 1024) used = int(n);
    }
  }
  return std::max(1, hw - used);
}

Result<ErrorFigures> errorFigures(const ImageRGBA& estimate, const ImageRGBA& reference,
                                  const DisplaySettings& display) {
  LoadedImage a{estimate, false}, b{reference, false};
  Result<CompareResult> c = compareImages(a, b, display);
  if (!c) return Result<ErrorFigures>::fail(c.error());
  Result<std::vector<float>> m = displayErrorMap(a, b, display);
  if (!m) return Result<ErrorFigures>::fail(m.error());
  ErrorFigures f;
  f.map = std::move(*m);
  f.psnr = c->psnrDisplay;
  f.rmse = c->rmseLinear;
  for (float e : f.map) f.maxError = std::max(f.maxError, double(e));
  return Result<ErrorFigures>::ok(std::move(f));
}

double psnrOfColumns(const std::vector<float>& map, int width, int height, int x0, int x1) {
  x0 = std::max(x0, 0), x1 = std::min(x1, width);
  if (x1 <= x0 || height <= 0) return std::nan("");
  double sum = 0.0;
  for (int y = 0; y < height; ++y)
    for (int x = x0; x < x1; ++x) sum += double(map[size_t(y) * width + x]) * map[size_t(y) * width + x];
  const double mse = sum / (double(x1 - x0) * height);
  return mse > 0.0 ? -10.0 * std::log10(mse) : INFINITY;
}

namespace {

// Only ever lowers the priority, which needs no privilege; the reference's workers inherit it.
void idlePriority() {
  sched_param p{};
  if (pthread_setschedparam(pthread_self(), SCHED_IDLE, &p) != 0) setpriority(PRIO_PROCESS, 0, 19);
}

}  // namespace

ReferenceJob::ReferenceJob(std::shared_ptr<const Scene> scene, std::shared_ptr<const Environment> env,
                           const CameraMatrices& camera, const ShadingSettings& shading, int targetWidth,
                           int targetHeight, const ErrorGrid& g, int threads, std::function<void()> onDone,
                           int subPixelBits) {
  thread_.start([this, scene, env, camera, shading, targetWidth, targetHeight, g, threads, onDone, subPixelBits] {
    idlePriority();
    const auto start = std::chrono::steady_clock::now();
    ReferenceOptions o;
    o.width = g.width;
    o.height = g.height;
    o.targetWidth = targetWidth;
    o.targetHeight = targetHeight;
    o.gridK = g.k;
    o.gridOffset = g.offset;
    o.subPixelBits = subPixelBits;
    o.threads = threads;
    o.progress = [this](double f) { progress_ = f; };
    o.cancel = &cancelled_;  // the rows not started are left out: an empty image
    try {
      if (!cancelled_) image_ = renderReference(*scene, *env, camera, shading, o);
      if (cancelled_) image_ = ImageRGBA{};
    } catch (const std::exception& e) {
      image_ = ImageRGBA{};
      error_ = std::string("reference failed: ") + e.what();
    }
    seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    done_ = true;
    if (onDone) onDone();
  });
}

ReferenceJob::~ReferenceJob() {
  cancel();
  thread_.join();
}

void resetErrorView(ErrorView& e) {
  if (e.job) {
    e.job->cancel();
    e.retired.push_back(std::move(e.job));
  }
  e.key.reset();
  e.reference.reset();
  e.figures.reset();
  e.estimateFrames = 0;
  e.lastReadback = -1e9;
}

}  // namespace diffenv
