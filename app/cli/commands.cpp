// commands.cpp — render, reference, compare and devices.
#include "app/cli/commands.h"

#include "app/cli/compare.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "app/cli/figures.h"
#include "app/cli/video.h"
#include "app/cli/view_legend.h"
#include "renderer/core/result.h"
#include "renderer/core/strings.h"
#include "renderer/cpu/reference.h"
#include "renderer/gpu/renderer.h"
#include "renderer/io/image_io.h"
#include "renderer/vk/context.h"
#include "renderer/vk/lifetime.h"
#include "shading_params.h"

namespace diffenv {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void save(const std::string& path, const ImageRGBA& img, const DisplaySettings& display, bool exrFloat) {
  WriteOptions wo;
  wo.display = display;
  wo.exrPixel = exrFloat ? ExrPixel::Float : ExrPixel::Half;
  Result<bool> w = writeImage(path, img, wo);
  if (!w) throw InputError{w.error()};
}

}  // namespace

bool validationRequested() {
  const char* v = std::getenv("DIFFENV_VALIDATION");
  return v && *v && std::string(v) != "0";
}

void checkOutputPath(const std::string& path, bool allowPng) {
  std::string ext = lowerExtension(path);
  if (ext != ".exr" && !(allowPng && ext == ".png"))
    throw InputError{path + ": unsupported output type '" + ext + "' (use .png or .exr)"};
  std::filesystem::path dir = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec))
    throw InputError{path + ": folder " + dir.string() + " does not exist"};
  if (std::filesystem::is_directory(path, ec)) throw InputError{path + ": is a folder"};
}

namespace {

// Checked before any work: the pattern, the folder (created), the video's ffmpeg.
void checkTurntable(const RenderOptions& o) {
  if (!o.turntable) throw InputError{"--video: only with --turntable N (the demo has its own: --demo --headless)"};
  checkFramePattern("-o", o.output);
  const std::string first = expandFramePattern(o.output, 0);
  const std::string ext = lowerExtension(first);
  if (ext != ".png" && ext != ".exr")
    throw InputError{o.output + ": unsupported output type '" + ext + "' (use .png or .exr)"};
  ensureWritableFolder("-o", std::filesystem::path(first).parent_path().string());
  if (!o.video.empty()) checkVideoOutput(o.video);
}

// --turntable: frame i at yaw + 360 i / N, each the mean of --frames renderer frames.
void renderTurntable(const RenderOptions& o, Renderer& r, const OrbitCamera& start, const ShadingSettings& shading,
                     const DisplaySettings& display, Size size) {
  Owned video{VideoPipe{}, [](VideoPipe& v) { closeVideo(v, false); }};  // removed on an early exit
  if (!o.video.empty()) *video = openVideo(checkVideoOutput(o.video), o.video, size.width, size.height, o.fps);
  for (uint32_t i = 0; i < o.turntable; ++i) {
    OrbitCamera cam = start;
    cam.yawDeg = wrapDegrees(start.yawDeg + 360.0 * double(i) / double(o.turntable));
    FrameInputs in{cameraMatrices(cam, int(size.width), int(size.height)), shading};
    renderFrames(r, in, o.frames);
    ImageRGBA img = readbackTarget(r);
    const std::string path = expandFramePattern(o.output, i);
    if (lowerExtension(path) == ".png") {
      drawFigureLabels(o.scene, in.camera, img, display);
      drawViewLegend(img, shading.view);
    }
    save(path, img, display, o.exrFloat);
    if (video->pipe) writeVideoFrame(*video, img, display);
  }
  closeVideo(*video, true);
  std::printf("%u frames: %s\n", o.turntable, o.output.c_str());
}

// --scale K: K times the size per side (the camera, and so the framing, is the same: cameraMatrices takes the
// aspect ratio, which K keeps). The result must be a size --size accepts.
Size scaledSize(Size size, uint32_t k) {
  const uint64_t w = uint64_t(size.width) * k, h = uint64_t(size.height) * k;
  if (w > 16384 || h > 16384)
    throw InputError{"--scale: " + std::to_string(k) + " x " + std::to_string(size.width) + "x" +
                     std::to_string(size.height) + " is " + std::to_string(w) + "x" + std::to_string(h) +
                     ", larger than 16384 per side"};
  return Size{uint32_t(w), uint32_t(h)};
}

}  // namespace

int runRender(const RenderOptions& o) {
  if (o.turntable || !o.video.empty()) checkTurntable(o);
  else checkOutputPath(o.output);
  Size size = scaledSize(sizeOf(o.scene.values), o.scale);
  const ShadingSettings& shading = o.scene.values.shading;
  const DisplaySettings display = displayForView(o.scene.values.display, shading.view);  // a debug view: the values
  Scene scene = loadSceneOption(o.scene.values.model, contentFrom(shading));
  Environment env = loadEnvironmentOption(o.scene.values.env);
  OrbitCamera cam = o.camera ? *o.camera : cameraFrom(o.scene, scene, double(size.width) / double(size.height));
  PyramidQuality pyramid = pyramidFrom(o.scene);

  ContextOptions co;
  co.deviceIndex = o.device;
  co.validation = validationRequested();
  Owned ctx{createContext(co), destroyContext};
  Owned renderer{createRenderer(*ctx, size.width, size.height), destroyRenderer};
  Renderer& r = *renderer;
  r.pyramidQuality = pyramid;
  setEnvironment(r, env);
  setScene(r, scene);
  if (o.scene.split) r.splitAt = o.scene.split->second, r.splitMethod = o.scene.split->first;  // a recipe's split view
  FrameInputs in{cameraMatrices(cam, int(size.width), int(size.height)), shading};
  const bool splitPrefiltered = o.scene.split && o.scene.split->first == DE_METHOD_PREFILTERED;
  if (shading.method == DE_METHOD_PREFILTERED || splitPrefiltered) {  // the levels shown, before the first frame
    requestPrefiltered(r, shading);
    stepPyramid(r, -1.0);
    if (o.time) std::fprintf(stderr, "%s\n", pyramidReport(r).c_str());
  }
  if (o.turntable) {
    renderTurntable(o, r, cam, shading, display, size);
    return 0;
  }
  std::vector<double> times = renderFrames(r, in, o.frames);
  ImageRGBA img = readbackTarget(r);
  if (lowerExtension(o.output) == ".png") {
    drawFigureLabels(o.scene, in.camera, img, display);  // figure6's "t = ..."
    drawViewLegend(img, shading.view);                   // the cone view's colour bar
  }
  save(o.output, img, display, o.exrFloat);
  if (o.time) std::printf("%.3f ms\n", median(times));
  return 0;
}

int runReference(const ReferenceCommandOptions& o) {
  checkOutputPath(o.output);
  Size size = sizeOf(o.scene.values);
  const ShadingSettings& shading = o.scene.values.shading;
  const DisplaySettings& display = o.scene.values.display;
  if (!(o.density >= 0.25 && o.density <= 64.0)) throw InputError{"--density: must be in 0.25 .. 64"};
  Scene scene = loadSceneOption(o.scene.values.model, contentFrom(shading));
  Environment env = loadEnvironmentOption(o.scene.values.env);
  OrbitCamera cam = cameraFrom(o.scene, scene, double(size.width) / double(size.height));

  ReferenceOptions ro;
  ro.width = int(size.width);
  ro.height = int(size.height);
  ro.threads = o.threads;
  ro.samplesPerTexel = o.density;
  ro.subPixelBits = o.subPixelBits;
  const bool tty = isatty(fileno(stderr));
  auto start = std::chrono::steady_clock::now();
  int lastPercent = -1;
  ro.progress = [&](double f) {
    int percent = int(std::floor(f * 100.0));
    if (percent == lastPercent) return;
    if (!tty && percent % 10 != 0 && percent != 100) return;
    lastPercent = percent;
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    double eta = f > 0.01 ? elapsed * (1.0 - f) / f : 0.0;
    std::fprintf(
        stderr,
        tty ? "\rreference: %3d%%  %.0f s elapsed, ~%.0f s left " : "reference: %3d%%  %.0f s elapsed, ~%.0f s left\n",
        percent, elapsed, eta);
    std::fflush(stderr);
  };
  ImageRGBA img = renderReference(scene, env, cameraMatrices(cam, ro.width, ro.height), shading, ro);
  if (tty) std::fprintf(stderr, "\n");
  save(o.output, img, display, o.exrFloat);
  return 0;
}

int runCompare(const CompareOptions& o) {
  if (!o.diff.empty()) checkOutputPath(o.diff);
  const DisplaySettings& display = o.settings.display;
  Result<LoadedImage> a = readImage(o.a);
  if (!a) throw InputError{a.error()};
  Result<LoadedImage> b = readImage(o.b);
  if (!b) throw InputError{b.error()};
  Result<CompareResult> c = compareImages(*a, *b, display);
  if (!c) throw InputError{o.a + " vs " + o.b + ": " + c.error()};
  if (!o.diff.empty()) {
    Result<std::vector<float>> err = displayErrorMap(*a, *b, display);
    if (!err) throw InputError{o.a + " vs " + o.b + ": " + err.error()};
    double scale = 0.0;
    ImageRGBA map = errorHeatMap(*err, c->width, c->height, o.diffScale, &scale);
    WriteOptions w;
    w.display = heatMapDisplay();
    w.overwrite = true;
    if (Result<bool> wr = writeImage(o.diff, map, w); !wr) throw InputError{wr.error()};
    std::fprintf(stderr, "diffenv: error map written to %s (colour bar 0 .. %.3g)\n", o.diff.c_str(), scale);
  }
  if (!o.minPsnr && !o.maxRmse) {
    std::printf("rmse=%.6g psnr=%.2f%s\n", c->rmseLinear, c->psnrDisplay, coverageFields(*c).c_str());
    return 0;
  }
  CompareVerdict v = judgeComparison(*c, CompareThresholds{o.minPsnr, o.maxRmse}, o.a, o.b);
  std::printf("%s\n", v.line.c_str());
  return v.pass ? 0 : 1;
}

int runDevices() {
  std::vector<DeviceInfo> devices = listDevices();
  if (devices.empty()) {
    std::printf("no Vulkan devices\n");
    return 1;
  }
  for (const DeviceInfo& d : devices)
    std::printf("%d: %s (%s, Vulkan %u.%u, driver %s, %u sub-pixel bits)\n", d.index, d.name.c_str(), d.type.c_str(),
                VK_API_VERSION_MAJOR(d.apiVersion), VK_API_VERSION_MINOR(d.apiVersion), d.driver.c_str(),
                d.subPixelBits);
  return 0;
}

}  // namespace diffenv
