// interaction_bench.cpp — the benchmark's script, its mirror-frame measurements and its two result files.
#include "app/viewer/interaction_bench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <nlohmann/json.hpp>

#include "app/viewer/session.h"
#include "app/viewer/ui.h"
#include "renderer/core/result.h"

namespace diffenv {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kDragPixelsPerSecond = 240.0;  // a steady drag: one turn (1200 px at 0.3 deg/px) in 5 s

enum class Stage { Warmup, Script, Done };

struct Row {
  FrameRecord f;
  std::string phase;
};

double median(std::vector<double> v) { return percentile(std::move(v), 50.0); }

double round2(double v) { return std::round(v * 100.0) / 100.0; }

}  // namespace

struct InteractionBench {
  std::string dir;
  bool quick = false;
  bool targetMirror = false;  // --frame-target mirror
  std::vector<BenchPhase> script;
  double total = 0.0;  // seconds
  Stage stage = Stage::Warmup;
  double firstPresent = -1.0;
  int presented = 0;
  double t0 = -1.0;  // the script's start
  double mirrorBeforeMs = -1.0, mirrorAfterMs = -1.0;
  uint32_t mirrorFrames = 40;
  bool dragging = false;
  double dragX = 0.0, dragY = 0.0, dragStart = 0.0;
  bool checkerOn = false;
  bool firstScriptRow = true;
  size_t phase = 0;          // the script's phase now (script.size(): done)
  double phaseStart = 0.0;   // seconds since t0
  uint32_t phaseFrames = 0;  // frames presented with this phase's input
  uint32_t minFrames = 1;    // a phase lasts its time and at least this many frames
  size_t injectedPhase = 0;  // the phase of the last injected input (the frame in flight)
  std::vector<Row> rows;
};

std::vector<BenchPhase> benchScript(bool quick) {
  const double k = quick ? 0.2 : 1.0;
  return {{"orbit", 5.0 * k}, {"slider", 4.0 * k}, {"still", 3.0 * k}, {"checker", 2.0 * k}};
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

}  // namespace

bool benchBetweenFrames(InteractionBench& b, ViewerSession& s, double now) {
  if (b.stage == Stage::Warmup) {
    // Past the first frames (pipelines compiled on first use, the window mapped).
    const double warm = b.quick ? 0.3 : 1.0;
    if (b.presented < 3 || now - b.firstPresent < warm) return false;
    b.mirrorBeforeMs = measureMirror(b, s);
    if (b.targetMirror)
      s.settings.budget.targetMs = float(std::clamp(b.mirrorBeforeMs, double(kMinTargetMs), double(kMaxTargetMs)));
    std::fprintf(stderr, "diffenv: benchmark: mirror frame %.1f ms at %ux%u, script %.1f s\n", b.mirrorBeforeMs,
                 s.presenter.swapchain.extent.width, s.presenter.swapchain.extent.height, b.total);
    b.stage = Stage::Script;
    b.t0 = timeNow();
    return true;
  } else if (b.stage == Stage::Script && b.phase >= b.script.size()) {
    if (b.dragging) pointerButton(s.window, GLFW_MOUSE_BUTTON_LEFT, false, false, b.dragX, b.dragY);
    b.dragging = false;
    b.mirrorAfterMs = measureMirror(b, s);
    b.stage = Stage::Done;
    requestClose(s.window);
    return true;
  }
  return false;
}

void benchInject(InteractionBench& b, ViewerSession& s, double now) {
  if (b.stage != Stage::Script) return;
  const double t = now - b.t0;
  const size_t next = benchAdvance(b.script, b.phase, t - b.phaseStart, b.phaseFrames, b.minFrames);
  if (next != b.phase) {
    b.phase = next;
    b.phaseStart = t;
    b.phaseFrames = 0;
  }
  b.injectedPhase = b.phase;
  if (b.phase >= b.script.size()) return;
  const std::string phase = b.script[b.phase].name;
  const double inPhase = t - b.phaseStart;
  if (phase == "orbit") {
    if (!b.dragging) {  // the left button goes down over the view, right of the panel
      int w = 0, h = 0;
      glfwGetWindowSize(s.window.handle, &w, &h);
      b.dragX = 0.6 * w;
      b.dragY = 0.5 * h;
      pointerButton(s.window, GLFW_MOUSE_BUTTON_LEFT, true, false, b.dragX, b.dragY);
      b.dragging = true;
    }
    pointerMoved(s.window, b.dragX + kDragPixelsPerSecond * inPhase, b.dragY);
    return;
  }
  if (b.dragging) {
    pointerButton(s.window, GLFW_MOUSE_BUTTON_LEFT, false, false, b.dragX, b.dragY);
    b.dragging = false;
  }
  if (phase == "slider") setSliderRoughness(s.settings.shading, sliderSweep(inPhase, b.script[b.phase].seconds));
  if (phase == "checker" && !b.checkerOn) {
    setRoughnessSource(s.settings.shading, RoughnessMode::Checker);
    b.checkerOn = true;
  }
}

void benchRecord(InteractionBench& b, const FrameRecord& f, double presentedAt) {
  if (b.stage == Stage::Warmup) {
    if (b.firstPresent < 0.0) b.firstPresent = presentedAt;
    b.presented++;
    return;
  }
  if (b.t0 < 0.0 || b.injectedPhase >= b.script.size()) return;
  if (b.injectedPhase == b.phase) b.phaseFrames++;
  Row r{f, b.script[b.injectedPhase].name};
  r.f.timeMs = (presentedAt - b.t0) * 1000.0;
  if (b.firstScriptRow) r.f.intervalMs = (presentedAt - b.t0) * 1000.0;  // not across the mirror measurement
  b.firstScriptRow = false;
  b.rows.push_back(r);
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
  std::vector<double> interval, gpu, render, tonemap, overlay, cpu, wait, present, ui, events, record;
  std::map<std::string, int> sizes, methods;
  for (const Row* r : rows) {
    const FrameRecord& f = r->f;
    if (f.intervalMs > 0.0) interval.push_back(f.intervalMs);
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

}  // namespace

void writeBenchResults(const InteractionBench& b, const ViewerSession& s) {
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
    if (mirror > 0.0) {
      ratios[std::string(p.name) + "_p50"] = round2(j["p50_ms"].get<double>() / mirror);
      ratios[std::string(p.name) + "_p95"] = round2(j["p95_ms"].get<double>() / mirror);
    }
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
               {"estimator", methodName(s.settings.shading.method)},
               {"samples", s.settings.shading.samples}};
  const std::string path = (fs::path(b.dir) / "summary.json").string();
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << summary.dump(2) << "\n";
  f.flush();
  if (!f) throw InputError{path + ": cannot write"};
  std::fprintf(stderr, "diffenv: benchmark: %zu frames, results in %s\n", b.rows.size(), b.dir.c_str());
}

}  // namespace diffenv
