// interaction_bench.cpp — the benchmark's script, its mirror-frame measurements, the moving frames' captures
// against their converged images, the grab's latency, the rest's CPU time and the result files.
#include "app/viewer/interaction_bench.h"

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <optional>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <nlohmann/json.hpp>

#include "app/cli/recipe.h"
#include "app/cli/text_overlay.h"
#include "app/viewer/session.h"
#include "app/viewer/ui.h"
#include "renderer/core/result.h"

namespace diffenv {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kDragPixelsPerSecond = 240.0;  // a steady drag: one turn (1200 px at 0.3 deg/px) in 5 s
constexpr uint32_t kCaptureEvery = 10;          // moving frames between two captures
constexpr uint32_t kQuickCaptureEvery = 2;      // --quick: the 1st, 3rd, ... (a loaded CI machine draws few)
constexpr double kRestCapS = 120.0;             // the rest phase stops waiting for convergence (quick: a fifth)
constexpr uint32_t kMaxReferenceFrames = 64;    // a converged image's corrected frames at most

enum class Stage { Warmup, Script, Done };

struct Row {
  FrameRecord f;
  std::string phase;
};

// A moving frame as the window showed it, the state it showed, and its PSNR against that state converged.
struct Capture {
  std::string phase;
  OrbitCamera camera;
  ShadingSettings shading;           // the user's, at that frame
  uint32_t method = 0, samples = 1;  // what the frame drew
  DisplayCapture image;
  double psnr = std::numeric_limits<double>::quiet_NaN();
  uint32_t referenceFrames = 0;
};

struct Grab {
  double at = 0.0;          // when the press happened (seconds on the script's clock)
  double latencyMs = -1.0;  // to the present of the first frame drawn with it
  double seenMs = 0.0;      // to the loop taking it in (the submission in flight, the work between frames)
  LoopProbe probe;          // what the loop was doing then
  double frameGpuMs = -1.0, framePresentMs = 0.0;  // the first moving frame's render and present call
  uint32_t frameWidth = 0;
};

struct Rest {
  double start = -1.0;  // the phase began (the estimator switched)
  double convergedAt = -1.0;
  double measureAt = -1.0;  // converged and the pyramid's worker done: the 5 s measured from here
  uint32_t frames = 0, spp = 0;
  double cpuStart = 0.0;  // process CPU seconds when the measurement began
  uint32_t presentedAtStart = 0;
  bool done = false, converged = false;
  double cpuPercent = -1.0;
  uint32_t framesDrawn = 0;  // presented in the measurement
};

double median(std::vector<double> v) { return percentile(std::move(v), 50.0); }

double round2(double v) { return std::round(v * 100.0) / 100.0; }

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

}  // namespace

struct InteractionBench {
  std::string dir;
  bool quick = false;
  bool targetMirror = false;  // --frame-target mirror
  std::vector<BenchPhase> script;
  double total = 0.0;  // seconds of the timed phases
  Stage stage = Stage::Warmup;
  double firstPresent = -1.0;
  int presented = 0;
  double t0 = -1.0;  // the script's start
  double mirrorBeforeMs = -1.0, mirrorAfterMs = -1.0;
  uint32_t mirrorFrames = 40;
  bool dragging = false;
  double dragX = 0.0, dragY = 0.0;
  bool checkerOn = false;
  bool firstScriptRow = true;
  size_t phase = 0;                  // the script's phase now (script.size(): done)
  double phaseStart = 0.0;           // seconds since t0
  uint32_t phaseFrames = 0;          // frames presented with this phase's input
  uint32_t minFrames = 1;            // a phase lasts its time and at least this many frames
  size_t injectedPhase = 0;          // the phase of the last injected input (the frame in flight)
  size_t enteredPhase = size_t(-1);  // the phase whose entry has been done
  std::vector<Row> rows;
  uint32_t scriptPresented = 0;  // frames presented since the script began
  // Moving frames of orbit and slider, counted per phase: every kCaptureEvery-th (--quick: from the first,
  // every kQuickCaptureEvery-th) is captured at the next iteration's top.
  uint32_t moving = 0;
  size_t movingPhase = size_t(-1);
  std::optional<Capture> due;
  std::vector<Capture> captures;
  GrabSchedule grab;
  int grabCycle = -1;  // the last cycle whose press was injected
  std::vector<Grab> grabs;
  bool awaitingGrab = false;
  Rest rest;
  std::map<std::string, std::string> convergence;  // the panel's line at the end of each phase
};

std::vector<BenchPhase> benchScript(bool quick) {
  const double k = quick ? 0.2 : 1.0;
  const GrabSchedule g = grabSchedule(quick);
  return {{"orbit", 5.0 * k},
          {"slider", 4.0 * k},
          {"still", 3.0 * k},
          {"checker", 2.0 * k},
          {"grab", g.cycles * (g.stillS + g.dragS)},
          {"rest", 5.0 * k}};
}

GrabSchedule grabSchedule(bool quick) {
  GrabSchedule g;
  if (quick) g = GrabSchedule{2, 0.4, 0.2};
  return g;
}

size_t benchAdvance(const std::vector<BenchPhase>& script, size_t phase, double inPhase, uint32_t frames,
                    uint32_t minFrames) {
  if (phase < script.size() && inPhase >= script[phase].seconds && frames >= minFrames) return phase + 1;
  return phase;
}

float sliderSweep(double t, double seconds) {
  if (!(seconds > 0.0)) return 0.0f;
  double u = std::clamp(t / seconds, 0.0, 1.0);
  return float(u < 0.5 ? 2.0 * u : 2.0 - 2.0 * u);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  size_t rank = size_t(std::ceil(std::clamp(p, 0.0, 100.0) / 100.0 * double(v.size())));
  return v[std::clamp<size_t>(rank, 1, v.size()) - 1];
}

double psnr8(const uint8_t* a, const uint8_t* b, size_t values) {
  double sum = 0.0;
  for (size_t i = 0; i < values; ++i) {
    const double d = double(a[i]) - double(b[i]);
    sum += d * d;
  }
  if (values == 0 || sum == 0.0) return std::numeric_limits<double>::infinity();
  return 10.0 * std::log10(255.0 * 255.0 / (sum / double(values)));
}

std::shared_ptr<InteractionBench> createInteractionBench(const ViewerOptions& o) {
  if (o.benchmarkDir.empty()) throw InputError{"--benchmark-interaction needs -o DIR"};
  if (!o.screenshot.empty()) throw InputError{"--benchmark-interaction and --screenshot cannot be combined"};
  std::error_code ec;
  if (fs::exists(o.benchmarkDir, ec) && !fs::is_directory(o.benchmarkDir, ec))
    throw InputError{"-o " + o.benchmarkDir + ": not a folder"};
  fs::create_directories(o.benchmarkDir, ec);
  if (ec) throw InputError{"-o " + o.benchmarkDir + ": cannot create the folder (" + ec.message() + ")"};
  auto b = std::make_shared<InteractionBench>();
  b->dir = o.benchmarkDir;
  b->quick = o.benchmarkQuick;
  b->targetMirror = o.frameTargetMirror;
  b->script = benchScript(o.benchmarkQuick);
  b->grab = grabSchedule(o.benchmarkQuick);
  for (const BenchPhase& p : b->script) b->total += p.seconds;
  b->mirrorFrames = o.benchmarkQuick ? 8 : 40;
  b->minFrames = o.benchmarkQuick ? 3 : 1;  // a loaded CI machine still sees every phase
  return b;
}

namespace {

// `render --roughness 0 --frames N --time` on the viewer's own renderer at the window's size: the
// median GPU time of the cheapest image of the scene. The running mean is restarted afterwards.
double measureMirror(InteractionBench& b, ViewerSession& s) {
  const VkExtent2D full = s.presenter.swapchain.extent;
  if (s.renderer.target.width != full.width || s.renderer.target.height != full.height)
    resizeTarget(s.renderer, full.width, full.height);
  ShadingSettings sh = s.settings.shading;
  sh.roughnessMode = RoughnessMode::Uniform;
  sh.uniformRoughness = 0.0f;
  FrameInputs in{cameraMatrices(s.home, int(full.width), int(full.height)), sh};
  std::vector<double> t = renderFrames(s.renderer, in, b.mirrorFrames);
  s.shown.reset();
  s.renderer.accumulated = 0;
  return median(t);
}

void releaseDrag(InteractionBench& b, ViewerSession& s) {
  if (b.dragging) pointerButton(s.window, GLFW_MOUSE_BUTTON_LEFT, false, false, b.dragX, b.dragY);
  b.dragging = false;
}

// The left button goes down over the view, right of the panel.
void pressDrag(InteractionBench& b, ViewerSession& s) {
  int w = 0, h = 0;
  glfwGetWindowSize(s.window.handle, &w, &h);
  b.dragX = 0.6 * w;
  b.dragY = 0.5 * h;
  pointerButton(s.window, GLFW_MOUSE_BUTTON_LEFT, true, false, b.dragX, b.dragY);
  b.dragging = true;
}

// The frame presented last, as the window showed it, with the state it showed.
void capture(InteractionBench& b, ViewerSession& s) {
  Capture c = std::move(*b.due);
  b.due.reset();
  c.camera = s.camera;
  c.shading = s.settings.shading;
  c.image = captureDisplayed(s.ctx, s.presenter, s.renderer.target.color, s.settings.display);
  b.captures.push_back(std::move(c));
}

}  // namespace

bool benchBetweenFrames(InteractionBench& b, ViewerSession& s, double now) {
  if (b.stage == Stage::Warmup) {
    // Past the first frames (pipelines compiled on first use, the window mapped).
    const double warm = b.quick ? 0.3 : 1.0;
    if (b.presented < 3 || now - b.firstPresent < warm) return false;
    b.mirrorBeforeMs = measureMirror(b, s);
    if (b.targetMirror)
      s.settings.budget.targetMs = float(std::clamp(b.mirrorBeforeMs, double(kMinTargetMs), double(kMaxTargetMs)));
    std::fprintf(stderr, "diffenv: benchmark: mirror frame %.1f ms at %ux%u, script %.1f s and the rest\n",
                 b.mirrorBeforeMs, s.presenter.swapchain.extent.width, s.presenter.swapchain.extent.height, b.total);
    b.stage = Stage::Script;
    b.t0 = timeNow();
    return true;
  }
  if (b.stage != Stage::Script) return false;
  if (b.due) {
    capture(b, s);
    return true;
  }
  if (b.phase < b.script.size()) return false;
  releaseDrag(b, s);
  b.mirrorAfterMs = measureMirror(b, s);
  b.stage = Stage::Done;
  requestClose(s.window);
  return true;
}

namespace {

// Once per phase, as it begins: what the panel would be set to.
void enterPhase(InteractionBench& b, ViewerSession& s, const std::string& phase, double now) {
  if (phase != "orbit") releaseDrag(b, s);
  if (phase == "grab") s.settings.shading.samples = kGrabSamples;  // the panel's samples slider
  if (phase == "rest") {
    s.settings.shading.method = DE_METHOD_PREFILTERED;  // the panel's estimator: what converges at once
    b.rest.start = now;
  }
}

void injectGrab(InteractionBench& b, ViewerSession& s, double inPhase, double now, const LoopProbe& probe) {
  const double cycleS = b.grab.stillS + b.grab.dragS;
  const int cycle = std::min(b.grab.cycles - 1, int(inPhase / cycleS));
  const double u = inPhase - cycle * cycleS;
  if (u < b.grab.stillS) {
    releaseDrag(b, s);
    return;
  }
  if (cycle != b.grabCycle) {  // the press: its time is when it was due, the loop may be busy past it
    releaseDrag(b, s);
    pressDrag(b, s);
    b.grabCycle = cycle;
    Grab g;
    g.at = b.phaseStart + cycle * cycleS + b.grab.stillS;
    g.seenMs = (now - b.t0 - g.at) * 1000.0;
    g.probe = probe;
    b.grabs.push_back(g);
    b.awaitingGrab = true;
  }
  pointerMoved(s.window, b.dragX + kDragPixelsPerSecond * (u - b.grab.stillS) + 1.0, b.dragY);
}

// Still until the view converged, then the measurement; the phase ends with it (or at the cap).
void watchRest(InteractionBench& b, ViewerSession& s, double now) {
  Rest& r = b.rest;
  const double cap = b.quick ? kRestCapS / 5.0 : kRestCapS;
  if (r.convergedAt < 0.0 && s.status.converged) {
    r.converged = true;
    r.convergedAt = now;
    r.frames = s.still.frames;
    r.spp = s.still.frames * std::max(1u, s.settings.shading.samples);
  }
  // The measurement starts once the levels of every t are built too: until then the worker's CPU and the
  // uploads of its levels (each restarts the mean) are work the viewer was asked for, not a failure to rest.
  if (r.convergedAt >= 0.0 && r.measureAt < 0.0 && (!pyramidBusy(s.renderer) || now - r.start > cap)) {
    r.measureAt = now;
    r.cpuStart = processCpuSeconds();
    r.presentedAtStart = b.scriptPresented;
  }
  if (r.convergedAt < 0.0 && now - r.start > cap) r.done = true;  // never converged: no measurement
  if (r.measureAt >= 0.0 && now - r.measureAt >= b.script[b.phase].seconds) {
    r.cpuPercent = 100.0 * (processCpuSeconds() - r.cpuStart) / (now - r.measureAt);
    r.framesDrawn = b.scriptPresented - r.presentedAtStart;
    r.done = true;
  }
}

}  // namespace

void benchInject(InteractionBench& b, ViewerSession& s, double now, const LoopProbe& probe) {
  if (b.stage != Stage::Script) return;
  const double t = now - b.t0;
  size_t next = benchAdvance(b.script, b.phase, t - b.phaseStart, b.phaseFrames, b.minFrames);
  if (b.phase < b.script.size() && std::string(b.script[b.phase].name) == "rest")
    next = b.rest.done ? b.phase + 1 : b.phase;
  if (next != b.phase) {
    b.convergence[b.script[b.phase].name] = s.status.convergence;
    b.phase = next;
    b.phaseStart = t;
    b.phaseFrames = 0;
  }
  b.injectedPhase = b.phase;
  if (b.phase >= b.script.size()) return;
  const std::string phase = b.script[b.phase].name;
  const double inPhase = t - b.phaseStart;
  if (b.enteredPhase != b.phase) {
    enterPhase(b, s, phase, now);
    b.enteredPhase = b.phase;
  }
  if (phase == "orbit") {
    if (!b.dragging) pressDrag(b, s);
    pointerMoved(s.window, b.dragX + kDragPixelsPerSecond * inPhase, b.dragY);
  } else if (phase == "slider") {
    setSliderRoughness(s.settings.shading, sliderSweep(inPhase, b.script[b.phase].seconds));
  } else if (phase == "checker" && !b.checkerOn) {
    setRoughnessSource(s.settings.shading, RoughnessMode::Checker);
    b.checkerOn = true;
  } else if (phase == "grab") {
    injectGrab(b, s, inPhase, now, probe);
  } else if (phase == "rest") {
    watchRest(b, s, now);
  }
}

double benchNextEvent(const InteractionBench& b, double now) {
  if (b.stage != Stage::Script || b.phase >= b.script.size()) return 0.05;
  const double inPhase = now - b.t0 - b.phaseStart;
  double next = b.script[b.phase].seconds - inPhase;
  if (std::string(b.script[b.phase].name) == "grab") {
    const double cycleS = b.grab.stillS + b.grab.dragS;
    const double u = std::fmod(inPhase, cycleS);
    next = u < b.grab.stillS ? b.grab.stillS - u : 0.0;
  }
  if (std::string(b.script[b.phase].name) == "rest" && b.rest.measureAt >= 0.0)
    next = b.rest.measureAt + b.script[b.phase].seconds - now;
  return std::clamp(next, 0.0, 1.0);
}

void benchRecord(InteractionBench& b, const FrameRecord& f, double presentedAt) {
  if (b.stage == Stage::Warmup) {
    if (b.firstPresent < 0.0) b.firstPresent = presentedAt;
    b.presented++;
    return;
  }
  if (b.t0 < 0.0 || b.injectedPhase >= b.script.size()) return;
  if (b.injectedPhase == b.phase) b.phaseFrames++;
  b.scriptPresented++;
  const std::string phase = b.script[b.injectedPhase].name;
  Row r{f, phase};
  r.f.timeMs = (presentedAt - b.t0) * 1000.0;
  if (b.firstScriptRow) r.f.intervalMs = (presentedAt - b.t0) * 1000.0;  // not across the mirror measurement
  b.firstScriptRow = false;
  b.rows.push_back(r);
  if ((phase == "orbit" || phase == "slider") && f.rendered && f.interactive) {
    if (b.movingPhase != b.injectedPhase) b.moving = 0, b.movingPhase = b.injectedPhase;
    const uint32_t every = b.quick ? kQuickCaptureEvery : kCaptureEvery;
    if (++b.moving % every == (b.quick ? 1u : 0u)) b.due = Capture{phase, {}, {}, f.method, f.samples, {}};
  }
  if (b.awaitingGrab && f.rendered && f.interactive) {
    Grab& g = b.grabs.back();
    g.latencyMs = (presentedAt - b.t0 - g.at) * 1000.0;
    g.frameGpuMs = f.gpu.render;
    g.framePresentMs = f.presentMs;
    g.frameWidth = f.width;
    b.awaitingGrab = false;
  }
}

namespace {

void writeCsv(const InteractionBench& b, const std::string& path) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << "time_ms,phase,interval_ms,gpu_ms,cpu_ms,width,height,method,spp,accumulated,interactive,restart,"
       "render_ms,tonemap_ms,overlay_ms,wait_ms,events_ms,app_ms,ui_ms,record_ms,present_ms,overlay_redrawn\n";
  char line[512];
  for (const Row& r : b.rows) {
    const FrameRecord& x = r.f;
    std::snprintf(line, sizeof(line),
                  "%.2f,%s,%.2f,%.2f,%.2f,%u,%u,%s,%u,%u,%d,%d,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%.2f,%d\n",
                  x.timeMs, r.phase.c_str(), x.intervalMs, x.gpu.total(), x.cpuMs(), x.width, x.height,
                  methodName(x.method), x.samples, x.accumulated, int(x.interactive), int(x.restart), x.gpu.render,
                  x.gpu.tonemap, x.gpu.overlay, x.waitMs, x.eventsMs, x.appMs, x.uiMs, x.recordMs, x.presentMs,
                  int(x.overlayRedrawn));
    f << line;
  }
  f.flush();
  if (!f) throw InputError{path + ": cannot write"};
}

json phaseSummary(const std::vector<const Row*>& rows) {
  std::vector<double> interval, gpu, render, tonemap, overlay, cpu, wait, present, ui, events, record, scale;
  std::map<std::string, int> sizes, methods;
  for (const Row* r : rows) {
    const FrameRecord& f = r->f;
    if (f.intervalMs > 0.0) interval.push_back(f.intervalMs);
    if (f.rendered && f.windowWidth > 0) scale.push_back(double(f.width) / double(f.windowWidth));
    if (f.gpu.render >= 0.0) {
      gpu.push_back(f.gpu.total());
      render.push_back(f.gpu.render);
      tonemap.push_back(f.gpu.tonemap);
      overlay.push_back(f.gpu.overlay);
    }
    cpu.push_back(f.cpuMs());
    wait.push_back(f.waitMs);
    present.push_back(f.presentMs);
    ui.push_back(f.uiMs);
    events.push_back(f.eventsMs);
    record.push_back(f.recordMs);
    sizes[std::to_string(f.width) + "x" + std::to_string(f.height)]++;
    methods[std::string(methodName(f.method)) + " " + std::to_string(f.samples) + " spp"]++;
  }
  double mean = 0.0;
  for (double v : interval) mean += v;
  if (!interval.empty()) mean /= double(interval.size());
  return json{{"p50_ms", round2(percentile(interval, 50.0))},
              {"p95_ms", round2(percentile(interval, 95.0))},
              {"mean_ms", round2(mean)},
              {"frames", rows.size()},
              {"scale_p50", round2(median(scale))},
              {"median_ms",
               {{"gpu", round2(median(gpu))},
                {"render", round2(median(render))},
                {"tonemap", round2(median(tonemap))},
                {"overlay", round2(median(overlay))},
                {"cpu", round2(median(cpu))},
                {"events", round2(median(events))},
                {"ui", round2(median(ui))},
                {"record", round2(median(record))},
                {"wait", round2(median(wait))},
                {"present", round2(median(present))}}},
              {"render_sizes", sizes},
              {"estimators", methods}};
}

// The converged image of a captured state at the window's size: prefiltered with the exact levels of its t,
// its first frame when the build's error estimate is below half a code value, else with corrected frames
// until the closed form says so (at most kMaxReferenceFrames). As on screen: 8-bit display values.
std::vector<unsigned char> convergedImage(ViewerSession& s, Capture& c) {
  Renderer& r = s.renderer;
  const VkExtent2D full = s.presenter.swapchain.extent;
  if (r.target.width != full.width || r.target.height != full.height) resizeTarget(r, full.width, full.height);
  ShadingSettings sh = c.shading;
  sh.method = DE_METHOD_PREFILTERED;
  requestPrefiltered(r, sh);
  stepPyramid(r, -1.0);
  const FrameInputs in{cameraMatrices(c.camera, int(full.width), int(full.height)), sh};
  updateFrameParams(r, in);
  uint32_t frames = 1;
  double rms = 0.0, variance = 0.0;
  if (prefilteredErrorEstimate(r, rms, variance))
    while (frames < kMaxReferenceFrames &&
           prefilteredMeanError(rms, variance, r.pyramidFrameWeight, std::max(1u, sh.samples), frames) > kHalfCodeValue)
      ++frames;
  renderFrames(r, in, frames);
  c.referenceFrames = frames;
  return toDisplay8(readbackTarget(r), s.settings.display);
}

// DIR/moving/NNNN.png (what the window showed) and NNNN.json: the state as a screenshot's recipe at the
// window's size, so that `render --settings NNNN.json` draws it whole.
void saveCapture(const InteractionBench& b, const ViewerSession& s, const Capture& c, size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%04zu", index);
  const fs::path dir = fs::path(b.dir) / "moving";
  ImageRGBA img;
  img.width = int(c.image.width);
  img.height = int(c.image.height);
  img.rgba.resize(size_t(img.width) * img.height * 4, 1.0f);
  float level[256];
  for (int v = 0; v < 256; ++v) level[v] = linearForDisplayLevel(v, s.settings.display);
  for (size_t i = 0; i < size_t(img.width) * img.height; ++i)
    for (int k = 0; k < 3; ++k) img.rgba[4 * i + k] = level[c.image.rgb[3 * i + k]];
  WriteOptions wo;
  wo.display = s.settings.display;
  Result<bool> w = writeImage((dir / (std::string(name) + ".png")).string(), img, wo);
  if (!w) throw InputError{w.error()};
  ShotRecipe rc;
  rc.settings = s.settings;
  rc.settings.shading = c.shading;
  rc.settings.shading.method = c.method;
  rc.settings.shading.samples = c.samples;
  rc.camera = c.camera;
  rc.width = c.image.width;
  rc.height = c.image.height;
  if (!(rc.camera->distance > 0.0))
    rc.camera->distance = framingDistance(c.camera.fovYDeg, double(rc.width) / double(std::max(1u, rc.height)));
  rc.frames = 1;
  rc.image = std::string(name) + ".png";
  rc.device = s.ctx.properties.deviceName;
  if (std::string err = saveRecipe((dir / (std::string(name) + ".json")).string(), rc); !err.empty())
    throw InputError{err};
}

void compareCaptures(InteractionBench& b, ViewerSession& s) {
  if (b.captures.empty()) return;
  std::error_code ec;
  fs::create_directories(fs::path(b.dir) / "moving", ec);
  if (ec) throw InputError{(fs::path(b.dir) / "moving").string() + ": cannot create the folder"};
  for (size_t i = 0; i < b.captures.size(); ++i) {
    Capture& c = b.captures[i];
    const std::vector<unsigned char> ref = convergedImage(s, c);
    std::vector<uint8_t> rgb(size_t(c.image.width) * c.image.height * 3);
    for (size_t p = 0; p < rgb.size() / 3; ++p)
      for (int k = 0; k < 3; ++k) rgb[3 * p + k] = ref[4 * p + k];
    if (rgb.size() == c.image.rgb.size()) c.psnr = psnr8(c.image.rgb.data(), rgb.data(), rgb.size());
    saveCapture(b, s, c, i);
  }
}

json psnrSummary(const InteractionBench& b, const std::string& phase) {
  std::vector<double> v;
  for (const Capture& c : b.captures)
    if (c.phase == phase && !std::isnan(c.psnr)) v.push_back(std::min(c.psnr, 99.0));
  if (v.empty()) return json::object();
  return json{
      {"psnr_p50", round2(percentile(v, 50.0))}, {"psnr_p5", round2(percentile(v, 5.0))}, {"psnr_frames", v.size()}};
}

json grabSummary(const InteractionBench& b) {
  std::vector<double> v;
  for (const Grab& g : b.grabs)
    if (g.latencyMs >= 0.0) v.push_back(g.latencyMs);
  // Per grab, the path: until the loop took the press in (the fence of the submission in flight, what it
  // was, the work between frames), then the first moving frame (its render and present call).
  json each = json::array();
  for (const Grab& g : b.grabs) {
    const LoopProbe& p = g.probe;
    const std::string inFlight = !p.inFlight                  ? "none"
                                 : p.inFlightRows == 0        ? "panel"
                                 : p.inFlightRows >= p.height ? "whole frame"
                                                              : "band " + std::to_string(p.inFlightRows) + "/" +
                                                                    std::to_string(p.height) + " rows";
    each.push_back(json{{"latency_ms", round2(g.latencyMs)},
                        {"seen_ms", round2(g.seenMs)},
                        {"fence_ms", round2(p.fenceMs)},
                        {"between_ms", round2(p.betweenMs)},
                        {"in_flight", inFlight},
                        {"in_flight_presented", p.inFlightPresented},
                        {"in_flight_gpu_ms", round2(p.inFlightGpuMs)},
                        {"first_frame_ms", round2(g.latencyMs - g.seenMs)},
                        {"first_frame_gpu_ms", round2(g.frameGpuMs)},
                        {"first_frame_present_ms", round2(g.framePresentMs)},
                        {"first_frame_width", g.frameWidth}});
  }
  return json{{"grabs", b.grabs.size()},
              {"latency_p50_ms", round2(percentile(v, 50.0))},
              {"latency_max_ms", round2(v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()))},
              {"samples", kGrabSamples},
              {"per_grab", each}};
}

json restSummary(const InteractionBench& b) {
  const Rest& r = b.rest;
  json j{{"converged", r.converged}, {"estimator", methodName(DE_METHOD_PREFILTERED)}};
  if (!r.converged) return j;
  j["converged_s"] = round2(r.convergedAt - r.start);
  j["converged_frames"] = r.frames;
  j["converged_spp"] = r.spp;
  j["cpu_percent"] = round2(r.cpuPercent);
  j["frames"] = r.framesDrawn;
  return j;
}

}  // namespace

void writeBenchResults(InteractionBench& b, ViewerSession& s) {
  compareCaptures(b, s);
  writeCsv(b, (fs::path(b.dir) / "frames.csv").string());
  json phases = json::object();
  const double mirror = b.mirrorAfterMs > 0.0 ? 0.5 * (b.mirrorBeforeMs + b.mirrorAfterMs) : b.mirrorBeforeMs;
  json ratios = json::object();
  for (const BenchPhase& p : b.script) {
    std::vector<const Row*> rows;
    for (const Row& r : b.rows)
      if (r.phase == p.name) rows.push_back(&r);
    json j = phaseSummary(rows);
    if (!rows.empty()) {
      const FrameRecord& last = rows.back()->f;
      j["accumulated_frames"] = last.accumulated;
      j["accumulated_spp"] = uint64_t(last.accumulated) * last.samples;
    }
    if (b.convergence.count(p.name)) j["convergence"] = b.convergence.at(p.name);
    if (mirror > 0.0) {
      ratios[std::string(p.name) + "_p50"] = round2(j["p50_ms"].get<double>() / mirror);
      ratios[std::string(p.name) + "_p95"] = round2(j["p95_ms"].get<double>() / mirror);
    }
    const std::string name = p.name;
    if (name == "orbit" || name == "slider") j.update(psnrSummary(b, name));
    if (name == "grab") j.update(grabSummary(b));
    if (name == "rest") j.update(restSummary(b));
    phases[p.name] = j;
  }
  const VkExtent2D e = s.presenter.swapchain.extent;
  const char* lp = std::getenv("LP_NUM_THREADS");
  json summary{{"phases", phases},
               {"size", std::to_string(e.width) + "x" + std::to_string(e.height)},
               {"device", std::string(s.ctx.properties.deviceName) + " (" + s.ctx.driverName + ")"},
               {"present_mode", s.status.presentMode},
               {"lp_num_threads", lp ? lp : ""},
               {"quick", b.quick},
               {"script_s", b.total},
               {"min_frames_per_phase", b.minFrames},
               {"mirror_ms", round2(mirror)},
               {"mirror_before_ms", round2(b.mirrorBeforeMs)},
               {"mirror_after_ms", round2(b.mirrorAfterMs)},
               {"mirror_frames", b.mirrorFrames},
               {"ratios_to_mirror", ratios},
               {"frame_budget",
                {{"enabled", s.settings.budget.enabled},
                 {"target_ms", round2(s.settings.budget.targetMs)},
                 {"pin_estimator", s.settings.budget.pinEstimator}}},
               // The user's, before the grab and rest phases change them.
               {"estimator", methodName(s.options->scene.values.shading.method)},
               {"samples", s.options->scene.values.shading.samples},
               {"pyramid", pyramidReport(s.renderer)}};
  const std::string path = (fs::path(b.dir) / "summary.json").string();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << summary.dump(2) << "\n";
  f.flush();
  if (!f) throw InputError{path + ": cannot write"};
  std::fprintf(stderr, "diffenv: benchmark: %zu frames, %zu moving frames compared, results in %s\n", b.rows.size(),
               b.captures.size(), b.dir.c_str());
}

}  // namespace diffenv
