// report.h — the bench's rows and what is made of them: results.csv, report.md, the targets, the summary.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace diffenv {

// Accumulation checkpoints after the camera stops: 1 frame, then the frames that fit in 1, 2, 4, 8 s.
inline constexpr int kCheckpoints = 5;
inline constexpr double kCheckpointMs[kCheckpoints] = {0.0, 1000.0, 2000.0, 4000.0, 8000.0};

// One run: a scene x environment x method x samples per pixel, timed at one resolution.
struct BenchRow {
  std::string timestamp;  // ISO 8601 UTC, when the run finished
  std::string scene, env, method;
  uint32_t spp = 0;
  uint32_t width = 0, height = 0;  // timing resolution
  uint32_t framesTimed = 0;
  double medianMs = 0, p10Ms = 0, p90Ms = 0;  // GPU time per frame (timestamps)
  double wallMs = 0;                          // wall time per frame of the timed batch (CPU clock)
  double cpuMs = 0;                           // process CPU time per frame of the timed batch (all threads)
  double memoryMb = 0;                        // device memory: target, environment, scene, pyramid if used
  double buildMs = 0;                         // pyramid build (prefiltered), else 0
  double correctedMs = 0;                     // prefiltered: GPU time of the frames after the first, else 0
  uint32_t refWidth = 0, refHeight = 0;
  double refDensity = 0;
  double coverage = 0;                 // fraction of reference pixels on the model (the error is over those)
  double rmse = 0;                     // of one frame, linear, over the model's pixels
  uint32_t frames[kCheckpoints] = {};  // frames accumulated at each checkpoint (frames[0] = 1)
  double psnr[kCheckpoints] = {};      // tone-mapped PSNR (dB) over the model's pixels at each checkpoint
  double fps() const { return medianMs > 0 ? 1000.0 / medianMs : 0.0; }
};

// What every row shares, and what the report needs besides the rows.
struct BenchInfo {
  std::string machine, device, driver, version, mode, command;
  int threads = 0;
  std::string started;  // ISO 8601 UTC
  double durationS = 0;
  std::string loadStart, loadEnd;  // /proc/loadavg
  uint32_t primaryW = 1280, primaryH = 720, secondaryW = 640, secondaryH = 360;
  uint32_t frameCap = 0;  // most frames accumulated at one checkpoint
  struct SceneInfo {
    std::string name, description;
  };
  std::vector<SceneInfo> scenes;
  struct EnvInfo {
    std::string name, source;
    int width = 0, height = 0;
  };
  std::vector<EnvInfo> envs;
  // A pyramid built from scratch for one scene (or the default scene's, or all of t in [0, 1]).
  struct PyramidInfo {
    std::string env, scene;
    int envW = 0, envH = 0;
    size_t levels = 0;
    uint32_t atlasW = 0, atlasH = 0;
    double mb = 0;
    double buildMs = 0;  // the levels' own build times
    double wallMs = 0;   // what a user waits for: spectra, plan, builds, uploads
    uint64_t nodes = 0;  // grid nodes of all levels
    std::string detail;  // the levels: t, grid, ms, builder
  };
  std::vector<PyramidInfo> pyramids;
  double mirrorMs = 0;  // the headless mirror frame at the primary size (every ratio's denominator)
  // The optional luminance clamp on the default scene: its bias (the clamped expectation against the
  // unclamped ground truth, exact, on the CPU) and what it buys (the clamped estimator's error against
  // the unclamped ground truth, beside the same estimator unclamped). PSNR over the model's pixels.
  struct ClampInfo {
    std::string env, method;
    uint32_t spp = 0;
    double clamp = 0;                        // per-sample luminance cap
    double multipleOfMean = 0;               // clamp / the environment's mean luminance
    double biasPsnr = 0;                     // clamped expectation vs ground truth (inf: no bias)
    uint32_t frames2s = 0;                   // frames accumulated in 2 s at the primary size
    double psnr1 = 0, psnr2s = 0;            // clamped estimator, 1 frame / 2 s
    double plainPsnr1 = 0, plainPsnr2s = 0;  // the same estimator without the clamp
  };
  std::vector<ClampInfo> clamps;
  std::vector<std::string> notes;
};

// The CSV: header and one line per row (every column filled).
std::string csvHeader();
std::string csvLine(const BenchRow& row, const BenchInfo& info);
// Writes header and rows atomically (temporary file, then rename). Throws std::runtime_error.
void writeCsv(const std::string& path, const std::vector<BenchRow>& rows, const BenchInfo& info);
// Writes `text` atomically. Throws std::runtime_error.
void writeTextFile(const std::string& path, const std::string& text);

// ---- the targets, evaluated on the default scene (first scene, first environment) at the primary size ----

struct EqualErrorLevel {
  double psnr = 0;
  std::vector<std::pair<std::string, double>> timeMs;  // per method present: time to reach psnr (inf: never)
  std::string best;  // fastest on-the-fly method other than paper that reaches it ("" if none)
  double bestMs = 0, paperMs = 0;
  double ratio = 0;  // paperMs / bestMs (inf when paper never reaches it; 0 when best does not)
};

struct TargetReport {
  std::string scene, env;
  bool havePrefiltered = false;
  double preFps = 0, preMs = 0, prePsnr = 0, prePsnr2s = 0, preBuildMs = 0;
  double prePsnrMin = 0, prePsnr2sMin = 0;   // over every scene and environment
  std::string prePsnrMinAt, prePsnr2sMinAt;  // "scene / env"
  double mirrorMs = 0, defaultBuildMs = 0, allBuildMs = 0;
  int preEnvW = 0, preEnvH = 0;
  bool haveOnTheFly = false;
  std::string otfMethod;  // the best config at >= 30 fps by 2 s PSNR (or the fastest config if none is that fast)
  uint32_t otfSpp = 0;
  double otfFps = 0, otfPsnr2s = 0;
  std::string acc2sMethod;  // the on-the-fly config with the best 2 s PSNR at any frame rate
  uint32_t acc2sSpp = 0;
  double acc2sFps = 0, acc2sPsnr = 0;
  std::vector<EqualErrorLevel> equalError;
};

// Time (ms) `method` needs to reach `psnr` on scene/env at w x h: min over spp of its accumulation curve.
double timeToReachPsnr(const std::vector<BenchRow>& rows, const std::string& scene, const std::string& env,
                       const std::string& method, uint32_t w, uint32_t h, double psnr);
TargetReport evaluateTargets(const std::vector<BenchRow>& rows, const BenchInfo& info,
                             const std::vector<double>& levels);

std::string reportMarkdown(const std::vector<BenchRow>& rows, const BenchInfo& info);
std::string summaryText(const std::vector<BenchRow>& rows, const BenchInfo& info);

}  // namespace diffenv
