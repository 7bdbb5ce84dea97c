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
#include "renderer/core/result.h"
#include "renderer/cpu/reference.h"
#include "renderer/gpu/renderer.h"
#include "renderer/vk/context.h"
#include "shading_params.h"

namespace diffenv {

namespace {

const char* kVersion = "diffenv 0.1.0";

// What a mode runs; flags override parts of it.
struct Plan {
  std::vector<uint32_t> methods, spp;
  std::vector<std::string> scenes;
  uint32_t refW = 320, refH = 180;
  double refDensity = 1.0;
  uint32_t warmup = 2, minFrames = 5, maxFrames = 60;
  double budgetMs = 1500;  // per resolution, for cheap configurations
  uint32_t frameCap = 4096;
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
                                : parseMethodList("--methods", o.methods);
  if (!o.spp.empty()) p.spp = parseSppList("--spp", o.spp);
  if (o.frames > 10000) throw InputError{"--frames: must be in 1 .. 10000"};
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
  std::vector<std::string> known = {"sphere-checker", "fig6", "textured"};
  p.scenes = o.scenes.empty() ? known : parseNameList("--scenes", o.scenes, known);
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
    Result<CompareResult> c = compareImages(LoadedImage{withoutSilhouetteMismatch(img, ref), false}, refImg);
    if (!c) throw std::runtime_error("bench: " + c.error());
    return psnrOverCoverage(c->psnrDisplay, coverage);
  };
  // One estimator run: frames in 2 s from its frame time at the primary size, then 1 frame and 2 s of
  // accumulation at the reference size.
  // One estimator run: 1 frame and `frames2s` frames of accumulation at the reference size.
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
    ImageRGBA clamped = cachedReference(s, e.env, e.name + tag, e.key, refShading, int(plan.refW), int(plan.refH),
                                        plan.refDensity, refsDir, kVersion);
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

void logPyramid(const BenchInfo::PyramidInfo& p) {
  std::fprintf(stderr, "pyramid for %s / %s: %zu levels, %ux%u atlas, %.1f MB, built in %.0f ms wall; %s\n",
               p.scene.c_str(), p.env.c_str(), p.levels, p.atlasW, p.atlasH, p.mb, p.wallMs, p.detail.c_str());
}

}  // namespace

int runBench(const BenchOptions& o) {
  auto wallStart = std::chrono::steady_clock::now();
  if (o.outDir.empty()) throw InputError{"-o: the output folder is required"};
  Plan plan = makePlan(o);
  const PyramidQuality pyramidQuality = parsePyramidQuality(o.pyramid);
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(o.outDir, ec) && !fs::is_directory(o.outDir, ec))
    throw InputError{"-o: " + o.outDir + " is not a folder"};
  const std::string csvPath = o.outDir + "/results.csv", pngPath = o.outDir + "/pareto.png",
                    mdPath = o.outDir + "/report.md", refsDir = o.outDir + "/refs";
  if (fs::exists(csvPath, ec) && !o.force)
    throw InputError{csvPath + " exists (use --force to replace it, or another -o folder)"};

  // Everything that can fail on the inputs fails here, before any work.
  std::vector<BenchScene> scenes;
  for (const std::string& s : plan.scenes) {
    if (s == "sphere-checker") scenes.push_back(makeCheckerSphereScene());
    else if (s == "fig6") scenes.push_back(makeFig6Scene());
    else scenes.push_back(makeTexturedScene(o.model));
  }
  std::vector<std::string> envPaths = {"builtin"};
  for (const std::string& e : o.envs) envPaths.push_back(e);
  std::vector<std::string> envNames;
  for (const std::string& e : envPaths) envNames.push_back(envShortName(e));
  envNames = uniqueNames(envNames);
  std::vector<BenchEnv> envs;
  for (size_t i = 0; i < envPaths.size(); ++i) {
    BenchEnv e;
    e.name = envNames[i];
    e.source = envPaths[i];
    e.env = loadEnvironmentOption(envPaths[i] == "builtin" ? std::string() : envPaths[i]);
    e.key = envKeyFor(envPaths[i], e.env);
    envs.push_back(std::move(e));
  }
  const std::string python = findPython(), script = findPlotScript();
  if (script.empty())
    throw std::runtime_error(
        "bench: the plotting script (app/bench/plot.py) not found (beside the executable, in ../share/diffenv or the source tree)");
  if (runProcess({python, script, "--check"}, true) != 0)
    throw std::runtime_error("bench: plotting needs " + python +
                             " with matplotlib (Debian: apt install python3-matplotlib)");
  fs::create_directories(o.outDir, ec);
  if (ec) throw InputError{"-o: cannot create " + o.outDir + ": " + ec.message()};

  BenchInfo info;
  info.machine = hostName() + " / " + cpuModel();
  info.version = kVersion;
  info.mode = o.quick ? "quick" : "full";
  info.command = o.commandLine;
  info.threads = benchThreads();
  info.started = isoTimeUtc();
  info.loadStart = loadAverage();
  info.frameCap = plan.frameCap;
  for (const BenchScene& s : scenes) info.scenes.push_back({s.name, s.description});
  for (const BenchEnv& e : envs)
    info.envs.push_back({e.name, e.source == "builtin" ? "built-in, generated in code" : e.source,
                         e.env.levels[0].width, e.env.levels[0].height});
  if (std::find(plan.methods.begin(), plan.methods.end(), DE_METHOD_PREFILTERED) != plan.methods.end())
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

  const uint32_t sizes[2][2] = {{info.primaryW, info.primaryH}, {info.secondaryW, info.secondaryH}};
  size_t totalRuns = 0;
  for (uint32_t m : plan.methods) totalRuns += m == DE_METHOD_PREFILTERED ? 1 : plan.spp.size();
  totalRuns *= scenes.size() * envs.size();

  ContextOptions co;
  co.deviceIndex = o.device;
  co.validation = validationRequested();
  VulkanContext ctx = createContext(co);
  info.device = ctx.properties.deviceName;
  info.driver = ctx.driverName;
  std::fprintf(stderr, "bench (%s): %zu runs on %s, %d threads; %zu scenes x %zu environments; reference %ux%u\n",
               info.mode.c_str(), totalRuns, info.device.c_str(), info.threads, scenes.size(), envs.size(), plan.refW,
               plan.refH);

  std::vector<BenchRow> rows;
  size_t done = 0;
  auto runStart = std::chrono::steady_clock::now();
  try {
    Renderer r = createRenderer(ctx, info.primaryW, info.primaryH);
    r.pyramidQuality = pyramidQuality;
    try {
      for (BenchEnv& e : envs) {
        setEnvironment(r, e.env);
        double buildMs = 0;
        if (info.mirrorMs == 0) info.mirrorMs = mirrorFrameMs(r, info.primaryW, info.primaryH, o.quick ? 10 : 40);
        if (std::find(plan.methods.begin(), plan.methods.end(), DE_METHOD_PREFILTERED) != plan.methods.end()) {
          info.pyramids.push_back(benchDefaultPyramid(r, e.name));
          logPyramid(info.pyramids.back());
          if (!o.quick) {
            info.pyramids.push_back(benchAllRoughness(r, e.name));
            logPyramid(info.pyramids.back());
          }
        }
        for (BenchScene& s : scenes) {
          setScene(r, s.scene);
          ShadingSettings refShading = s.shading;
          refShading.background = false;
          ImageRGBA ref = cachedReference(s, e.env, e.name, e.key, refShading, int(plan.refW), int(plan.refH),
                                          plan.refDensity, refsDir, kVersion);
          LoadedImage refImg{ref, false};
          const double coverage = fractionCovered(ref);
          for (uint32_t method : plan.methods) {
            std::vector<uint32_t> spps = method == DE_METHOD_PREFILTERED ? std::vector<uint32_t>{16} : plan.spp;
            if (method == DE_METHOD_PREFILTERED) {  // this scene's levels, from scratch (pyramid_bench.h)
              info.pyramids.push_back(benchScenePyramid(r, e.name, s.name, s.shading));
              buildMs = info.pyramids.back().wallMs;
              logPyramid(info.pyramids.back());
            }
            for (uint32_t spp : spps) {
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
              base.coverage = coverage;
              base.buildMs = method == DE_METHOD_PREFILTERED ? buildMs : 0.0;
              BenchRow res[2] = {base, base};
              for (int k = 0; k < 2; ++k) {
                ensureTargetSize(r, sizes[k][0], sizes[k][1]);
                FrameInputs in{cameraMatrices(s.camera, int(sizes[k][0]), int(sizes[k][1])), sh};
                FrameTiming t = timeFrames(r, in, plan.warmup, plan.minFrames, plan.maxFrames, plan.budgetMs);
                if (method == DE_METHOD_PREFILTERED) {  // the first frame alone, and the corrected ones after it
                  res[k].correctedMs = medianOf(t.ms);
                  FrameTiming first = timeFirstFrames(r, in, plan.warmup, std::max(plan.minFrames, 5u));
                  t.ms = first.ms;
                  t.wallMsPerFrame = first.wallMsPerFrame;
                }
                res[k].width = sizes[k][0];
                res[k].height = sizes[k][1];
                res[k].framesTimed = uint32_t(t.ms.size());
                res[k].medianMs = medianOf(t.ms);
                res[k].p10Ms = percentileOf(t.ms, 10);
                res[k].p90Ms = percentileOf(t.ms, 90);
                res[k].wallMs = t.wallMsPerFrame;
                res[k].cpuMs = t.cpuMsPerFrame;
                res[k].memoryMb = frameMemoryBytes(r, method) / 1048576.0;
                res[k].frames[0] = 1;
                for (int c = 1; c < kCheckpoints; ++c)
                  res[k].frames[c] = method == DE_METHOD_PREFILTERED
                                         ? prefilteredFramesWithin(kCheckpointMs[c], res[k].medianMs,
                                                                   res[k].correctedMs, plan.frameCap)
                                         : framesWithin(kCheckpointMs[c], res[k].medianMs, plan.frameCap);
              }
              // Error: one running mean at the reference size, read back at every checkpoint of both rows.
              std::vector<uint32_t> checkpoints;
              for (const BenchRow& row : res)
                for (int c = 0; c < kCheckpoints; ++c) checkpoints.push_back(row.frames[c]);
              std::sort(checkpoints.begin(), checkpoints.end());
              checkpoints.erase(std::unique(checkpoints.begin(), checkpoints.end()), checkpoints.end());
              ensureTargetSize(r, plan.refW, plan.refH);
              ShadingSettings errShading = sh;
              errShading.background = false;
              FrameInputs errIn{cameraMatrices(s.camera, int(plan.refW), int(plan.refH)), errShading};
              std::vector<ImageRGBA> images = accumulateCheckpoints(r, errIn, checkpoints);
              std::map<uint32_t, CompareResult> errors;
              for (size_t i = 0; i < checkpoints.size(); ++i) {
                Result<CompareResult> c =
                    compareImages(LoadedImage{withoutSilhouetteMismatch(images[i], ref), false}, refImg);
                if (!c) throw std::runtime_error("bench: " + c.error());
                errors[checkpoints[i]] = *c;
              }
              std::string stamp = isoTimeUtc();
              for (BenchRow& row : res) {
                row.timestamp = stamp;
                row.rmse = rmseOverCoverage(errors[1].rmseLinear, coverage);
                for (int c = 0; c < kCheckpoints; ++c)
                  row.psnr[c] = psnrOverCoverage(errors[row.frames[c]].psnrDisplay, coverage);
                rows.push_back(row);
              }
              ++done;
              double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - runStart).count();
              double eta = elapsed / double(done) * double(totalRuns - done);
              std::fprintf(
                  stderr,
                  "[%zu/%zu] %s %s %s %u spp: %.2f ms (%.1f fps) at %ux%u, %.2f ms at %ux%u; %.2f dB, 2 s: %.2f dB  (eta %s)\n",
                  done, totalRuns, s.name.c_str(), e.name.c_str(), methodName(method), spp, res[0].medianMs,
                  res[0].fps(), res[0].width, res[0].height, res[1].medianMs, res[1].width, res[1].height,
                  res[0].psnr[0], res[0].psnr[2], duration(eta).c_str());
            }
          }
          writeCsv(csvPath, rows, info);  // after every scene: a partial run leaves its rows
        }
        if (!scenes.empty() && scenes[0].name == "sphere-checker") {
          ShadingSettings refShading = scenes[0].shading;
          refShading.background = false;
          ImageRGBA ref = cachedReference(scenes[0], e.env, e.name, e.key, refShading, int(plan.refW), int(plan.refH),
                                          plan.refDensity, refsDir, kVersion);
          clampStudy(r, scenes[0], e, ref, plan, o.quick ? std::vector<double>{64} : std::vector<double>{8, 64, 512},
                     o.quick ? 4 : 16, refsDir, info);
        }
      }
    } catch (...) {
      destroyRenderer(r);
      throw;
    }
    destroyRenderer(r);
  } catch (...) {
    destroyContext(ctx);
    throw;
  }
  destroyContext(ctx);

  info.durationS = std::chrono::duration<double>(std::chrono::steady_clock::now() - wallStart).count();
  info.loadEnd = loadAverage();
  writeCsv(csvPath, rows, info);
  writeTextFile(mdPath, reportMarkdown(rows, info));
  plot(python, script, csvPath, pngPath);
  std::printf("%s", summaryText(rows, info).c_str());
  std::printf("wrote %s, %s, %s\n", csvPath.c_str(), mdPath.c_str(), pngPath.c_str());
  return 0;
}

}  // namespace diffenv
