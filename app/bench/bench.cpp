// bench.cpp — `diffenv bench -o DIR`: runs the matrix, shows progress, writes results.csv, report.md and pareto.png.
#include "app/bench/bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>

#include "app/bench/gpu.h"
#include "app/bench/pyramid_bench.h"
#include "app/bench/refs.h"
#include "app/bench/report.h"
#include "app/bench/system.h"
#include "app/cli/commands.h"
#include "app/cli/scene_options.h"
#include "app/cli/settings_table.h"
#include "renderer/core/result.h"
#include "renderer/core/settings.h"
#include "renderer/cpu/reference.h"
#include "renderer/gpu/renderer.h"
#include "renderer/vk/context.h"
#include "renderer/vk/lifetime.h"
#include "shading_params.h"

namespace diffenv {

namespace {

// The reference cache's key and the CSV's version column: the version the build defines (CMake's
// PROJECT_VERSION), so a new release never reads an old release's references.
const std::string kVersion = std::string("diffenv ") + DIFFENV_VERSION;

// What a mode runs; flags override parts of it.
struct Plan {
  std::vector<uint32_t> methods, spp;
  std::vector<std::string> scenes;
  uint32_t refW = 320, refH = 180;
  double refDensity = 1.0;
  uint32_t warmup = 2, minFrames = 5, maxFrames = 60;
  double budgetMs = 1500;  // per resolution, for cheap configurations
  uint32_t frameCap = 4096;
  DisplaySettings display;  // --tonemap: the PSNR's display transform
  float envRotationDeg = 0.0f;
};

Plan makePlan(const BenchOptions& o) {
  Plan p;
  if (o.quick) {
    p.spp = {1, 16};
    p.refW = 160;
    p.refH = 90;
    p.refDensity = 0.5;
    p.warmup = 1;
    p.minFrames = 3;
    p.maxFrames = 3;
    p.budgetMs = 0;
    p.frameCap = 128;
  } else {
    for (uint32_t s = 1; s <= 256; s *= 2) p.spp.push_back(s);
  }
  p.methods = o.methods.empty() ? std::vector<uint32_t>{DE_METHOD_PAPER, DE_METHOD_STRATIFIED, DE_METHOD_FILTERED,
                                                        DE_METHOD_PREFILTERED}
                                : methodIds(o.methods);
  if (!o.spp.empty()) p.spp = sortedUnique(o.spp);
  p.envRotationDeg = o.settings.shading.envRotationDeg;  // checked by the table's flags
  p.display.tonemap = o.settings.display.tonemap;
  if (o.frames > 0) {
    p.minFrames = o.frames;
    p.maxFrames = std::max(p.maxFrames, o.frames);
  }
  if (!o.refSize.empty()) {
    Size s = parseSize(o.refSize);
    if (s.width > 4096 || s.height > 4096) throw InputError{"--ref-size: at most 4096x4096"};
    p.refW = s.width;
    p.refH = s.height;
  }
  if (o.refDensity != 0.0) {
    if (!(o.refDensity >= 0.25 && o.refDensity <= 64.0)) throw InputError{"--ref-density: must be in 0.25 .. 64"};
    p.refDensity = o.refDensity;
  }
  p.scenes = o.scenes.empty() ? kBenchScenes : firstOccurrences(o.scenes);
  if (o.model.empty()) {
    bool asked = !o.scenes.empty() && std::find(p.scenes.begin(), p.scenes.end(), "textured") != p.scenes.end();
    if (asked) throw InputError{"--scenes: 'textured' needs --model FILE (a glTF with a roughness texture)"};
    p.scenes.erase(std::remove(p.scenes.begin(), p.scenes.end(), "textured"), p.scenes.end());
  }
  return p;
}

struct BenchEnv {
  std::string name, source, key;
  Environment env;
};

std::string envKeyFor(const std::string& path, const Environment& env) {
  if (path.empty() || path == "builtin")
    return "builtin " + std::to_string(env.levels.empty() ? 0 : env.levels[0].width);
  std::error_code ec;
  auto size = std::filesystem::file_size(path, ec);
  auto mtime = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
  return std::filesystem::absolute(path).string() + " " + std::to_string(size) + " " + std::to_string(mtime);
}

// The GPU image with its silhouette disagreements taken out: where the rasteriser and the reference's
// ray cast disagree on whether a pixel is on the model (a pixel centre on the edge), the pixel is set to
// the reference's. One such pixel, model against black, outweighed every estimator error (it alone set a
// ~40 dB floor over the model's pixels); coverage is geometry, not the kernel. `excluded` counts them.
ImageRGBA withoutSilhouetteMismatch(ImageRGBA gpu, const ImageRGBA& ref, size_t* excluded = nullptr) {
  size_t n = size_t(ref.width) * ref.height, count = 0;
  if (gpu.width != ref.width || gpu.height != ref.height) return gpu;
  for (size_t i = 0; i < n; ++i)
    if ((gpu.rgba[4 * i + 3] > 0.5f) != (ref.rgba[4 * i + 3] > 0.5f)) {
      for (int c = 0; c < 4; ++c) gpu.rgba[4 * i + c] = ref.rgba[4 * i + c];
      ++count;
    }
  if (excluded) *excluded = count;
  return gpu;
}

double fractionCovered(const ImageRGBA& ref) {
  size_t n = size_t(ref.width) * ref.height, covered = 0;
  for (size_t i = 0; i < n; ++i) covered += ref.rgba[4 * i + 3] > 0.5f;
  return n ? double(covered) / double(n) : 0.0;
}

std::string duration(double s) {
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), int(std::fmod(s, 3600) / 60));
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(std::fmod(s, 60)));
  else std::snprintf(buf, sizeof buf, "%.0fs", s);
  return buf;
}

// Runs the plotter: app/bench/plot.py results.csv pareto.png. Throws std::runtime_error when it fails.
void plot(const std::string& python, const std::string& script, const std::string& csv, const std::string& png) {
  int rc = runProcess({python, script, csv, png});
  if (rc != 0)
    throw std::runtime_error("bench: " + script + " failed (exit " + std::to_string(rc) + "); " + png + " not written");
}

// The luminance clamp's bias and benefit on scene `s` in environment `e` (BenchInfo::ClampInfo): for each
// cap (`caps`: multiples of the environment's mean luminance), the clamped CPU expectation and the clamped GPU estimator (stratified: unbiased but for the clamp)
// against the unclamped ground truth `ref`, beside the same estimator unclamped.
void clampStudy(Renderer& r, const BenchScene& s, const BenchEnv& e, const ImageRGBA& ref, const Plan& plan,
                const std::vector<double>& caps, uint32_t spp, const std::string& refsDir, BenchInfo& info) {
  setScene(r, s.scene);  // the matrix above left its last scene in the renderer
  const double coverage = fractionCovered(ref);
  LoadedImage refImg{ref, false};
  auto psnrOf = [&](const ImageRGBA& img) {
    Result<CompareResult> c =
        compareImages(LoadedImage{withoutSilhouetteMismatch(img, ref), false}, refImg, plan.display);
    if (!c) throw std::runtime_error("bench: " + c.error());
    return psnrOverCoverage(c->psnrDisplay, coverage);
  };
  // One estimator run at the reference size: its first frame and the mean of `frames2s` frames (the frames
  // that fit in 2 s at the primary size, worked out below).
  auto estimate = [&](float cap, uint32_t frames2s, double& psnr1, double& psnr2s) {
    ShadingSettings sh = s.shading;
    sh.method = DE_METHOD_STRATIFIED;
    sh.samples = spp;
    sh.luminanceClamp = cap;
    sh.background = false;
    ensureTargetSize(r, plan.refW, plan.refH);
    std::vector<uint32_t> cps = frames2s > 1 ? std::vector<uint32_t>{1, frames2s} : std::vector<uint32_t>{1};
    std::vector<ImageRGBA> images =
        accumulateCheckpoints(r, FrameInputs{cameraMatrices(s.camera, int(plan.refW), int(plan.refH)), sh}, cps);
    psnr1 = psnrOf(images.front());
    psnr2s = psnrOf(images.back());
  };
  // The frames that fit in 2 s, from the unclamped frame time at the primary size (the clamp is a
  // min() per sample: it does not change the cost), the same count for every run below.
  ShadingSettings timed = s.shading;
  timed.method = DE_METHOD_STRATIFIED;
  timed.samples = spp;
  ensureTargetSize(r, info.primaryW, info.primaryH);
  FrameTiming t = timeFrames(r, FrameInputs{cameraMatrices(s.camera, int(info.primaryW), int(info.primaryH)), timed},
                             plan.warmup, plan.minFrames, plan.maxFrames, 0.0);
  const uint32_t frames2s = framesWithin(2000.0, medianOf(t.ms), plan.frameCap);
  // Caps as multiples of the environment's mean luminance (Rec. 709), so that they mean the same in a
  // dim studio and under a 3e4 sun.
  const EnvLevel& top = e.env.levels[0];
  double sum = 0;
  for (size_t i = 0; i + 3 < top.rgba.size(); i += 4)
    sum += 0.2126 * top.rgba[i] + 0.7152 * top.rgba[i + 1] + 0.0722 * top.rgba[i + 2];
  const double meanLum = top.rgba.empty() ? 1.0 : sum / double(top.rgba.size() / 4);
  double plain1 = 0, plain2 = 0;
  estimate(0.0f, frames2s, plain1, plain2);
  for (double multiple : caps) {
    const double cap = multiple * meanLum;
    BenchInfo::ClampInfo c;
    c.env = e.name;
    c.method = methodName(DE_METHOD_STRATIFIED);
    c.spp = spp;
    c.clamp = cap;
    c.multipleOfMean = multiple;
    c.frames2s = frames2s;
    ShadingSettings refShading = s.shading;
    refShading.background = false;
    refShading.luminanceClamp = float(cap);
    char tag[32];
    std::snprintf(tag, sizeof tag, "-clamp%gx", multiple);
    ImageRGBA clamped =
        cachedReference(s, e.env, e.name + tag, e.key, refShading, int(plan.refW), int(plan.refH), plan.refDensity,
                        refsDir, kVersion, nullptr, int(r.ctx->properties.limits.subPixelPrecisionBits));
    c.biasPsnr = psnrOf(clamped);
    estimate(float(cap), frames2s, c.psnr1, c.psnr2s);
    c.plainPsnr1 = plain1;
    c.plainPsnr2s = plain2;
    info.clamps.push_back(c);
    std::fprintf(stderr,
                 "clamp %.3g (%g x mean) on %s / %s: bias %.2f dB; stratified %u spp, %u frames: %.2f dB clamped, "
                 "%.2f dB unclamped\n",
                 cap, multiple, s.name.c_str(), e.name.c_str(), c.biasPsnr, spp, frames2s, c.psnr2s, plain2);
  }
}

// Everything the run needs, checked before any work: a bad flag or file fails here.
struct BenchSetup {
  Plan plan;
  std::string csvPath, pngPath, mdPath, refsDir;
  std::vector<BenchScene> scenes;
  std::vector<BenchEnv> envs;
  std::string python, script;     // the plotter
  PyramidQuality pyramidQuality;  // --pyramid
};

BenchSetup prepareBench(const BenchOptions& o) {
  if (o.outDir.empty()) throw InputError{"-o: the output folder is required"};
  BenchSetup b;
  b.plan = makePlan(o);
  b.pyramidQuality = parsePyramidQuality(o.pyramid);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(o.outDir, ec) && !fs::is_directory(o.outDir, ec))
    throw InputError{"-o: " + o.outDir + " is not a folder"};
  b.csvPath = o.outDir + "/results.csv";
  b.pngPath = o.outDir + "/pareto.png";
  b.mdPath = o.outDir + "/report.md";
  b.refsDir = o.outDir + "/refs";
  if (fs::exists(b.csvPath, ec) && !o.force)
    throw InputError{b.csvPath + " exists (use --force to replace it, or another -o folder)"};
  for (const std::string& s : b.plan.scenes) {
    if (s == "sphere-checker") b.scenes.push_back(makeCheckerSphereScene());
    else if (s == "fig6") b.scenes.push_back(makeFig6Scene());
    else b.scenes.push_back(makeTexturedScene(o.model));
    b.scenes.back().shading.envRotationDeg = b.plan.envRotationDeg;
  }
  std::vector<std::string> envPaths = {"builtin"};
  for (const std::string& e : o.envs) envPaths.push_back(e);
  std::vector<std::string> envNames;
  for (const std::string& e : envPaths) envNames.push_back(envShortName(e));
  envNames = uniqueNames(envNames);
  for (size_t i = 0; i < envPaths.size(); ++i) {
    BenchEnv e;
    e.name = envNames[i];
    e.source = envPaths[i];
    e.env = loadEnvironmentOption(envPaths[i] == "builtin" ? std::string() : envPaths[i]);
    e.key = envKeyFor(envPaths[i], e.env);
    b.envs.push_back(std::move(e));
  }
  b.python = findPython();
  b.script = findPlotScript();
  if (b.script.empty())
    throw std::runtime_error(
        "bench: the plotting script (app/bench/plot.py) not found (beside the executable, in ../share/diffenv or the source tree)");
  if (runProcess({b.python, b.script, "--check"}, true) != 0)
    throw std::runtime_error("bench: plotting needs " + b.python +
                             " with matplotlib (Debian: apt install python3-matplotlib)");
  fs::create_directories(o.outDir, ec);
  if (ec) throw InputError{"-o: cannot create " + o.outDir + ": " + ec.message()};
  return b;
}

// What every row and the report share, and the notes that explain the numbers.
BenchInfo describeRun(const BenchOptions& o, const BenchSetup& b) {
  BenchInfo info;
  info.machine = hostName() + " / " + cpuModel();
  info.version = kVersion;
  info.mode = o.quick ? "quick" : "full";
  info.command = o.commandLine;
  info.threads = benchThreads();
  info.started = isoTimeUtc();
  info.loadStart = loadAverage();
  info.frameCap = b.plan.frameCap;
  for (const BenchScene& s : b.scenes) info.scenes.push_back({s.name, s.description});
  for (const BenchEnv& e : b.envs)
    info.envs.push_back({e.name, e.source == "builtin" ? "built-in, generated in code" : e.source,
                         e.env.levels[0].width, e.env.levels[0].height});
  const std::vector<uint32_t>& methods = b.plan.methods;
  if (std::find(methods.begin(), methods.end(), DE_METHOD_PREFILTERED) != methods.end())
    info.notes.push_back(
        "prefiltered runs once, at 16 spp: its first frame is one pyramid lookup per pixel, the frames after it "
        "add an unbiased estimate of the pyramid's error with 16 samples per pixel (the viewer's default).");
  info.notes.push_back(
      "Error: the GPU image at the reference size (same camera and aspect) against the CPU ground truth, "
      "both without background, so the error is over the model's pixels only (the MSE divided by the "
      "fraction of pixels the model covers). Pixels on which the rasteriser and the reference's ray cast "
      "disagree about coverage (a pixel centre on a silhouette; typically 0-3 per image) are left out: "
      "one of them, model against black, outweighs every estimator error.");
  info.notes.push_back(
      "Frame times include the background pass; the pyramid build is not in any frame time. build_ms is "
      "the wall time of building the scene's levels from scratch (stepPyramid to the end). Prefiltered: "
      "median_ms is its first frame (the pyramid's lookup), corrected_ms the frames after it (the pyramid "
      "plus an unbiased estimate of its error, at the row's spp), and the checkpoints count frames so.");
  return info;
}

void logPyramid(const BenchInfo::PyramidInfo& p) {
  std::fprintf(stderr, "pyramid for %s / %s: %zu levels, %ux%u atlas, %.1f MB, built in %.0f ms wall; %s\n",
               p.scene.c_str(), p.env.c_str(), p.levels, p.atlasW, p.atlasH, p.mb, p.wallMs, p.detail.c_str());
}

// One configuration's reference image and the fraction of its pixels on the model.
struct Reference {
  ImageRGBA image;
  double coverage = 0;
};

// Frame times at `width` x `height` into `row`, and the checkpoints (frames in 1, 2, 4, 8 s at that rate).
void timeRow(Renderer& r, const BenchScene& s, const ShadingSettings& sh, const Plan& plan, uint32_t width,
             uint32_t height, BenchRow& row) {
  ensureTargetSize(r, width, height);
  FrameInputs in{cameraMatrices(s.camera, int(width), int(height)), sh};
  FrameTiming t = timeFrames(r, in, plan.warmup, plan.minFrames, plan.maxFrames, plan.budgetMs);
  const bool prefiltered = sh.method == DE_METHOD_PREFILTERED;
  if (prefiltered) {  // the first frame alone, and the corrected ones after it
    row.correctedMs = medianOf(t.ms);
    FrameTiming first = timeFirstFrames(r, in, plan.warmup, std::max(plan.minFrames, 5u));
    t.ms = first.ms;
    t.wallMsPerFrame = first.wallMsPerFrame;
  }
  row.width = width;
  row.height = height;
  row.framesTimed = uint32_t(t.ms.size());
  row.medianMs = medianOf(t.ms);
  row.p10Ms = percentileOf(t.ms, 10);
  row.p90Ms = percentileOf(t.ms, 90);
  row.wallMs = t.wallMsPerFrame;
  row.cpuMs = t.cpuMsPerFrame;
  row.memoryMb = frameMemoryBytes(r, sh.method) / 1048576.0;
  row.frames[0] = 1;
  for (int c = 1; c < kCheckpoints; ++c)
    row.frames[c] = prefiltered
                        ? prefilteredFramesWithin(kCheckpointMs[c], row.medianMs, row.correctedMs, plan.frameCap)
                        : framesWithin(kCheckpointMs[c], row.medianMs, plan.frameCap);
}

// The error of both rows: one running mean at the reference size, read back at every checkpoint of either.
void measureError(Renderer& r, const BenchScene& s, const ShadingSettings& sh, const Plan& plan, const Reference& ref,
                  BenchRow (&rows)[2]) {
  std::vector<uint32_t> checkpoints;
  for (const BenchRow& row : rows)
    for (int c = 0; c < kCheckpoints; ++c) checkpoints.push_back(row.frames[c]);
  std::sort(checkpoints.begin(), checkpoints.end());
  checkpoints.erase(std::unique(checkpoints.begin(), checkpoints.end()), checkpoints.end());
  ensureTargetSize(r, plan.refW, plan.refH);
  ShadingSettings errShading = sh;
  errShading.background = false;
  FrameInputs errIn{cameraMatrices(s.camera, int(plan.refW), int(plan.refH)), errShading};
  std::vector<ImageRGBA> images = accumulateCheckpoints(r, errIn, checkpoints);
  const LoadedImage refImg{ref.image, false};
  std::map<uint32_t, CompareResult> errors;
  for (size_t i = 0; i < checkpoints.size(); ++i) {
    Result<CompareResult> c =
        compareImages(LoadedImage{withoutSilhouetteMismatch(images[i], ref.image), false}, refImg, plan.display);
    if (!c) throw std::runtime_error("bench: " + c.error());
    errors[checkpoints[i]] = *c;
  }
  const std::string stamp = isoTimeUtc();
  for (BenchRow& row : rows) {
    row.timestamp = stamp;
    row.rmse = rmseOverCoverage(errors[1].rmseLinear, ref.coverage);
    for (int c = 0; c < kCheckpoints; ++c)
      row.psnr[c] = psnrOverCoverage(errors[row.frames[c]].psnrDisplay, ref.coverage);
  }
}

// The matrix, and its progress lines: every method x spp of every scene in every environment.
class MatrixRun {
 public:
  MatrixRun(const BenchSetup& b, BenchInfo& info, std::vector<BenchRow>& rows) : b_(b), info_(info), rows_(rows) {
    for (uint32_t m : b.plan.methods) total_ += m == DE_METHOD_PREFILTERED ? 1 : b.plan.spp.size();
    total_ *= b.scenes.size() * b.envs.size();
  }
  size_t total() const { return total_; }

  void run(Renderer& r, const BenchOptions& o) {
    for (const BenchEnv& e : b_.envs) {
      setEnvironment(r, e.env);
      double buildMs = 0;
      if (info_.mirrorMs == 0) info_.mirrorMs = mirrorFrameMs(r, info_.primaryW, info_.primaryH, o.quick ? 10 : 40);
      const std::vector<uint32_t>& methods = b_.plan.methods;
      const bool prefiltered = std::find(methods.begin(), methods.end(), DE_METHOD_PREFILTERED) != methods.end();
      if (prefiltered) {  // the default scene's levels and all of t, from scratch (pyramid_bench.h)
        info_.pyramids.push_back(benchDefaultPyramid(r, e.name));
        logPyramid(info_.pyramids.back());
        if (!o.quick) {
          info_.pyramids.push_back(benchAllRoughness(r, e.name));
          logPyramid(info_.pyramids.back());
        }
      }
      for (const BenchScene& s : b_.scenes) {
        setScene(r, s.scene);
        const Reference ref = reference(r, s, e);
        for (uint32_t method : b_.plan.methods) {
          if (method == DE_METHOD_PREFILTERED) {  // this scene's levels, from scratch
            info_.pyramids.push_back(benchScenePyramid(r, e.name, s.name, s.shading));
            buildMs = info_.pyramids.back().wallMs;
            logPyramid(info_.pyramids.back());
          }
          std::vector<uint32_t> spps = method == DE_METHOD_PREFILTERED ? std::vector<uint32_t>{16} : b_.plan.spp;
          for (uint32_t spp : spps) runOne(r, s, e, ref, method, spp, method == DE_METHOD_PREFILTERED ? buildMs : 0.0);
        }
        writeCsv(b_.csvPath, rows_, info_);  // after every scene: a partial run leaves its rows
      }
      if (!b_.scenes.empty() && b_.scenes[0].name == "sphere-checker")
        clampStudy(r, b_.scenes[0], e, reference(r, b_.scenes[0], e).image, b_.plan,
                   o.quick ? std::vector<double>{64} : std::vector<double>{8, 64, 512}, o.quick ? 4 : 16, b_.refsDir,
                   info_);
    }
  }

 private:
  Reference reference(const Renderer& r, const BenchScene& s, const BenchEnv& e) const {
    ShadingSettings refShading = s.shading;
    refShading.background = false;
    Reference ref;
    ref.image =
        cachedReference(s, e.env, e.name, e.key, refShading, int(b_.plan.refW), int(b_.plan.refH), b_.plan.refDensity,
                        b_.refsDir, kVersion, nullptr, int(r.ctx->properties.limits.subPixelPrecisionBits));
    ref.coverage = fractionCovered(ref.image);
    return ref;
  }

  void runOne(Renderer& r, const BenchScene& s, const BenchEnv& e, const Reference& ref, uint32_t method, uint32_t spp,
              double buildMs) {
    const Plan& plan = b_.plan;
    ShadingSettings sh = s.shading;
    sh.method = method;
    sh.samples = spp;
    BenchRow base;
    base.scene = s.name;
    base.env = e.name;
    base.method = methodName(method);
    base.spp = spp;
    base.refWidth = plan.refW;
    base.refHeight = plan.refH;
    base.refDensity = plan.refDensity;
    base.coverage = ref.coverage;
    base.buildMs = buildMs;
    BenchRow res[2] = {base, base};
    timeRow(r, s, sh, plan, info_.primaryW, info_.primaryH, res[0]);
    timeRow(r, s, sh, plan, info_.secondaryW, info_.secondaryH, res[1]);
    measureError(r, s, sh, plan, ref, res);
    for (const BenchRow& row : res) rows_.push_back(row);
    ++done_;
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    double eta = elapsed / double(done_) * double(total_ - done_);
    std::fprintf(
        stderr,
        "[%zu/%zu] %s %s %s %u spp: %.2f ms (%.1f fps) at %ux%u, %.2f ms at %ux%u; %.2f dB, 2 s: %.2f dB  (eta %s)\n",
        done_, total_, s.name.c_str(), e.name.c_str(), methodName(method), spp, res[0].medianMs, res[0].fps(),
        res[0].width, res[0].height, res[1].medianMs, res[1].width, res[1].height, res[0].psnr[0], res[0].psnr[2],
        duration(eta).c_str());
  }

  const BenchSetup& b_;
  BenchInfo& info_;
  std::vector<BenchRow>& rows_;
  size_t total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

CLI::App* addBenchCommand(CLI::App& app, BenchOptions& o) {
  CLI::App* cmd = app.add_subcommand("bench",
                                     "benchmark every method x samples per pixel x scene x environment: "
                                     "frame time, memory, error against the CPU ground truth");
  cmd->add_option("-o,--output", o.outDir, "output folder: results.csv, report.md, pareto.png, refs/")->required();
  cmd->add_option("--env", o.envs, "an HDR environment file, repeatable (the built-in one is always included)");
  cmd->add_option("--model", o.model, "a .gltf/.glb with a metallicRoughness texture (the 'textured' scene)");
  cmd->add_flag("--quick", o.quick, "CI smoke run: spp 1,16, 3 frames, 160x90 reference (< 5 min on 2 cores)");
  cmd->add_option("--methods", o.methods, "comma-separated subset of " + joinNames(kMethodNames))
      ->delimiter(',')
      ->transform(CLI::IsMember(kMethodNames, CLI::ignore_case));
  cmd->add_option("--spp", o.spp, "comma-separated samples per pixel (default 1,2,4,...,256)")
      ->delimiter(',')
      ->check(CLI::Range(1u, 65536u));
  cmd->add_option("--frames", o.frames, "timed frames per run, at least (default 5; quick 3)")
      ->check(CLI::Range(0u, 10000u));
  cmd->add_option("--scenes", o.scenes, "comma-separated subset of sphere-checker,fig6,textured")
      ->delimiter(',')
      ->check(CLI::IsMember(kBenchScenes));
  cmd->add_option("--ref-size", o.refSize, "reference size WxH (default 320x180; quick 160x90)");
  cmd->add_option("--ref-density", o.refDensity, "reference quadrature density (default 1; quick 0.5)");
  cmd->add_option("--device", o.device, "Vulkan device index (see `diffenv devices`)");
  cmd->add_option("--pyramid", o.pyramid, "prefiltered: the pyramid's quality, as for render (nodes=N,...)");
  cmd->add_flag("--force", o.force, "replace an existing results.csv in the output folder");
  addSettingFlags(*cmd, o.settings, kBench, "");  // --env-rotation, --tonemap (the PSNR's display curve)
  return cmd;
}

int runBench(const BenchOptions& o) {
  auto wallStart = std::chrono::steady_clock::now();
  const BenchSetup b = prepareBench(o);
  BenchInfo info = describeRun(o, b);
  std::vector<BenchRow> rows;
  {
    ContextOptions co;
    co.deviceIndex = o.device;
    co.validation = validationRequested();
    Owned ctx{createContext(co), destroyContext};
    info.device = ctx->properties.deviceName;
    info.driver = ctx->driverName;
    MatrixRun matrix(b, info, rows);
    std::fprintf(stderr, "bench (%s): %zu runs on %s, %d threads; %zu scenes x %zu environments; reference %ux%u\n",
                 info.mode.c_str(), matrix.total(), info.device.c_str(), info.threads, b.scenes.size(), b.envs.size(),
                 b.plan.refW, b.plan.refH);
    Owned renderer{createRenderer(*ctx, info.primaryW, info.primaryH), destroyRenderer};
    renderer->pyramidQuality = b.pyramidQuality;
    matrix.run(*renderer, o);
  }  // the renderer and the context go before the report is written
  info.durationS = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  info.loadEnd = loadAverage();
  writeCsv(b.csvPath, rows, info);
  writeTextFile(b.mdPath, reportMarkdown(rows, info));
  plot(b.python, b.script, b.csvPath, b.pngPath);
  std::printf("%s", summaryText(rows, info).c_str());
  std::printf("wrote %s, %s, %s\n", b.csvPath.c_str(), b.mdPath.c_str(), b.pngPath.c_str());
  return 0;
}

}  // namespace diffenv
