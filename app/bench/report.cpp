// report.cpp — results.csv, the targets evaluated on the rows, report.md and the printed summary.
#include "app/bench/report.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "app/bench/bench.h"
#include "renderer/core/settings.h"

namespace diffenv {

namespace {

std::string num(double v, const char* fmt) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  if (std::isnan(v)) return "nan";
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string ms(double v) {
  if (std::isinf(v)) return "never";
  if (v >= 10000) return num(v / 1000.0, "%.0f s");
  if (v >= 1000) return num(v / 1000.0, "%.2f s");
  return num(v, v >= 100 ? "%.0f ms" : v >= 10 ? "%.1f ms" : "%.2f ms");
}

const BenchRow* findRow(const std::vector<BenchRow>& rows, const std::string& scene, const std::string& env,
                        const std::string& method, uint32_t spp, uint32_t w, uint32_t h) {
  for (const BenchRow& r : rows)
    if (r.scene == scene && r.env == env && r.method == method && r.spp == spp && r.width == w && r.height == h)
      return &r;
  return nullptr;
}

}  // namespace

std::string csvHeader() {
  return "timestamp,machine,device,driver,threads,version,mode,scene,env,method,spp,width,height,frames_timed,"
         "median_ms,p10_ms,p90_ms,wall_ms,cpu_ms,fps,memory_mb,build_ms,corrected_ms,ref_width,ref_height,ref_density,coverage,rmse,psnr,"
         "frames_1s,psnr_1s,frames_2s,psnr_2s,frames_4s,psnr_4s,frames_8s,psnr_8s";
}

std::string csvLine(const BenchRow& r, const BenchInfo& info) {
  std::vector<std::string> f = {r.timestamp,
                                info.machine,
                                info.device,
                                info.driver,
                                std::to_string(info.threads),
                                info.version,
                                info.mode,
                                r.scene,
                                r.env,
                                r.method,
                                std::to_string(r.spp),
                                std::to_string(r.width),
                                std::to_string(r.height),
                                std::to_string(r.framesTimed),
                                num(r.medianMs, "%.3f"),
                                num(r.p10Ms, "%.3f"),
                                num(r.p90Ms, "%.3f"),
                                num(r.wallMs, "%.3f"),
                                num(r.cpuMs, "%.3f"),
                                num(r.fps(), "%.2f"),
                                num(r.memoryMb, "%.2f"),
                                num(r.buildMs, "%.1f"),
                                num(r.correctedMs, "%.3f"),
                                std::to_string(r.refWidth),
                                std::to_string(r.refHeight),
                                num(r.refDensity, "%g"),
                                num(r.coverage, "%.4f"),
                                num(r.rmse, "%.6g"),
                                num(r.psnr[0], "%.2f")};
  for (int k = 1; k < kCheckpoints; ++k) {
    f.push_back(std::to_string(r.frames[k]));
    f.push_back(num(r.psnr[k], "%.2f"));
  }
  std::string line;
  for (size_t i = 0; i < f.size(); ++i) {
    if (i) line += ',';
    line += csvEscape(f[i]);
  }
  return line;
}

void writeTextFile(const std::string& path, const std::string& text) {
  std::string tmp = path + ".tmp." + std::to_string(getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    out.flush();
    if (!out) {
      std::filesystem::remove(tmp);
      throw std::runtime_error(path + ": cannot write");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw std::runtime_error(path + ": cannot write (" + ec.message() + ")");
  }
}

void writeCsv(const std::string& path, const std::vector<BenchRow>& rows, const BenchInfo& info) {
  std::string text = csvHeader() + "\n";
  for (const BenchRow& r : rows) text += csvLine(r, info) + "\n";
  writeTextFile(path, text);
}

double timeToReachPsnr(const std::vector<BenchRow>& rows, const std::string& scene, const std::string& env,
                       const std::string& method, uint32_t w, uint32_t h, double psnr) {
  double best = std::numeric_limits<double>::infinity();
  for (const BenchRow& r : rows) {
    if (r.scene != scene || r.env != env || r.method != method || r.width != w || r.height != h) continue;
    std::vector<AccumPoint> curve;
    uint32_t last = 0;
    for (int k = 0; k < kCheckpoints; ++k) {
      uint32_t n = std::max(1u, r.frames[k]);
      if (k > 0 && n <= last) continue;  // capped or too slow: the same image as the previous checkpoint
      // Prefiltered: the first frame, then corrected frames at their own cost.
      const double t = r.correctedMs > 0 ? r.medianMs + double(n - 1) * r.correctedMs : double(n) * r.medianMs;
      curve.push_back({t, r.psnr[k]});
      last = n;
    }
    best = std::min(best, timeToReach(curve, psnr));
  }
  return best;
}

namespace {

// The default scene and environment at the primary size: the prefiltered row, and of the on-the-fly rows
// the best at >= 30 fps (else the fastest) and the best after 2 s at any rate. Returns the methods seen.
std::set<std::string> evaluatePrimaryRows(const std::vector<BenchRow>& rows, uint32_t W, uint32_t H, TargetReport& t) {
  std::set<std::string> present;
  const BenchRow* fastest = nullptr;
  const BenchRow* bestAt30 = nullptr;
  const BenchRow* best2s = nullptr;
  for (const BenchRow& r : rows) {
    if (r.scene != t.scene || r.env != t.env || r.width != W || r.height != H) continue;
    present.insert(r.method);
    if (r.method == "prefiltered") {
      t.havePrefiltered = true;
      t.preFps = r.fps();
      t.preMs = r.medianMs;
      t.prePsnr = r.psnr[0];
      t.prePsnr2s = r.psnr[2];
      t.preBuildMs = r.buildMs;
      continue;
    }
    t.haveOnTheFly = true;
    if (!fastest || r.medianMs < fastest->medianMs) fastest = &r;
    if (r.fps() >= 30.0 && (!bestAt30 || r.psnr[2] > bestAt30->psnr[2])) bestAt30 = &r;
    if (!best2s || r.psnr[2] > best2s->psnr[2]) best2s = &r;
  }
  if (best2s) {
    t.acc2sMethod = best2s->method;
    t.acc2sSpp = best2s->spp;
    t.acc2sFps = best2s->fps();
    t.acc2sPsnr = best2s->psnr[2];
  }
  if (const BenchRow* pick = bestAt30 ? bestAt30 : fastest) {
    t.otfMethod = pick->method;
    t.otfSpp = pick->spp;
    t.otfFps = pick->fps();
    t.otfPsnr2s = pick->psnr[2];
  }
  return present;
}

// Every scene x environment: the worst first prefiltered frame and the worst running mean after 2 s.
void evaluateWorstPrefiltered(const std::vector<BenchRow>& rows, uint32_t W, uint32_t H, TargetReport& t) {
  t.prePsnrMin = t.prePsnr2sMin = std::numeric_limits<double>::infinity();
  for (const BenchRow& r : rows) {
    if (r.method != "prefiltered" || r.width != W || r.height != H) continue;
    if (r.psnr[0] < t.prePsnrMin) t.prePsnrMin = r.psnr[0], t.prePsnrMinAt = r.scene + " / " + r.env;
    if (r.psnr[2] < t.prePsnr2sMin) t.prePsnr2sMin = r.psnr[2], t.prePsnr2sMinAt = r.scene + " / " + r.env;
  }
}

// The time each present method needs to reach `psnr`; the best of stratified and filtered against paper.
EqualErrorLevel equalErrorAt(const std::vector<BenchRow>& rows, const TargetReport& t,
                             const std::set<std::string>& present, uint32_t W, uint32_t H, double psnr) {
  EqualErrorLevel e;
  e.psnr = psnr;
  e.paperMs = e.bestMs = std::numeric_limits<double>::infinity();
  for (const char* m : kMethodNames) {
    if (!present.count(m)) continue;
    const double tm = timeToReachPsnr(rows, t.scene, t.env, m, W, H, psnr);
    e.timeMs.push_back({m, tm});
    const std::string name = m;
    if (name == "paper") e.paperMs = tm;
    if ((name == "stratified" || name == "filtered") && tm < e.bestMs) {
      e.bestMs = tm;
      e.best = m;
    }
  }
  if (std::isinf(e.bestMs)) e.best.clear();
  e.ratio = e.best.empty() ? 0.0 : e.paperMs / e.bestMs;
  return e;
}

}  // namespace

TargetReport evaluateTargets(const std::vector<BenchRow>& rows, const BenchInfo& info,
                             const std::vector<double>& levels) {
  TargetReport t;
  if (info.scenes.empty() || info.envs.empty()) return t;
  t.scene = info.scenes[0].name;
  t.env = info.envs[0].name;
  t.preEnvW = info.envs[0].width;
  t.preEnvH = info.envs[0].height;
  const uint32_t W = info.primaryW, H = info.primaryH;
  const std::set<std::string> present = evaluatePrimaryRows(rows, W, H, t);
  evaluateWorstPrefiltered(rows, W, H, t);
  t.mirrorMs = info.mirrorMs;
  for (const auto& p : info.pyramids) {
    if (p.env != t.env) continue;
    if (p.scene == "default") t.defaultBuildMs = p.wallMs;
    if (p.scene == "all t in [0, 1]") t.allBuildMs = p.wallMs;
  }
  for (double p : levels) t.equalError.push_back(equalErrorAt(rows, t, present, W, H, p));
  return t;
}

namespace {

const std::vector<double> kLevels = {30.0, 35.0, 40.0, 45.0};

std::string verdict(bool ok) { return ok ? "**met**" : "**missed**"; }

// Paper's longest measured accumulation on the default scene: a lower bound for "never".
double paperHorizonMs(const std::vector<BenchRow>& rows, const TargetReport& t, const BenchInfo& info) {
  double h = 0;
  for (const BenchRow& r : rows)
    if (r.scene == t.scene && r.env == t.env && r.method == "paper" && r.width == info.primaryW &&
        r.height == info.primaryH)
      h = std::max(h, double(r.frames[kCheckpoints - 1]) * r.medianMs);
  return h;
}

std::string ratioText(const EqualErrorLevel& e, double horizon) {
  if (e.best.empty()) return "n/a (no on-the-fly method gets there)";
  if (std::isinf(e.paperMs))
    return "> " + num(horizon / e.bestMs, "%.1f") + "x (paper never, within " + ms(horizon) + ")";
  return num(e.ratio, "%.1f") + "x";
}

void targetsSection(std::ostringstream& md, const std::vector<BenchRow>& rows, const BenchInfo& info) {
  TargetReport t = evaluateTargets(rows, info, kLevels);
  md << "## Targets\n\nScene `" << t.scene << "`, environment `" << t.env << "`, " << info.primaryW << "x"
     << info.primaryH << ". PSNR is over the model's pixels, against the CPU ground truth at the reference size.\n\n";
  md << "| target | measured | verdict |\n|---|---|---|\n";
  if (t.havePrefiltered) {
    const double m = t.mirrorMs;
    auto ratio = [&](double x) { return m > 0 ? num(x / m, "%.1f") + "x the mirror frame" : std::string("-"); };
    md << "| prefiltered >= 60 fps | " << num(t.preFps, "%.1f") << " fps | " << verdict(t.preFps >= 60) << " |\n";
    md << "| prefiltered first frame <= 1.1x the mirror frame (" << ms(m) << ") | " << ms(t.preMs) << ", "
       << ratio(t.preMs) << " | " << verdict(m > 0 && t.preMs <= 1.1 * m) << " |\n";
    md << "| prefiltered PSNR >= 45 dB, first frame | " << num(t.prePsnr, "%.2f") << " dB; worst of every scene and "
       << "environment " << num(t.prePsnrMin, "%.2f") << " dB (" << t.prePsnrMinAt << ") | "
       << verdict(t.prePsnrMin >= 45) << " |\n";
    md << "| prefiltered running mean >= 50 dB within 2 s | " << num(t.prePsnr2s, "%.2f") << " dB; worst "
       << num(t.prePsnr2sMin, "%.2f") << " dB (" << t.prePsnr2sMinAt << ") | " << verdict(t.prePsnr2sMin >= 50)
       << " |\n";
    if (t.defaultBuildMs > 0)
      md << "| pyramid of the default scene (" << t.preEnvW << "x" << t.preEnvH << ") <= 25x the mirror frame | "
         << ms(t.defaultBuildMs) << ", " << ratio(t.defaultBuildMs) << " | "
         << verdict(m > 0 && t.defaultBuildMs <= 25 * m) << " |\n";
    if (t.allBuildMs > 0)
      md << "| pyramid of all t in [0, 1] <= 100x the mirror frame | " << ms(t.allBuildMs) << ", "
         << ratio(t.allBuildMs) << " | " << verdict(m > 0 && t.allBuildMs <= 100 * m) << " |\n";
  }
  if (t.haveOnTheFly) {
    md << "| best on-the-fly >= 30 fps orbiting | " << t.otfMethod << " " << t.otfSpp
       << " spp: " << num(t.otfFps, "%.1f") << " fps | " << verdict(t.otfFps >= 30) << " |\n";
    md << "| ... and >= 40 dB within 2 s of stopping | " << num(t.otfPsnr2s, "%.2f") << " dB after 2 s | "
       << verdict(t.otfFps >= 30 && t.otfPsnr2s >= 40) << " |\n";
    md << "| (best 2 s PSNR at any frame rate) | " << t.acc2sMethod << " " << t.acc2sSpp
       << " spp: " << num(t.acc2sPsnr, "%.2f") << " dB at " << num(t.acc2sFps, "%.1f") << " fps | "
       << (t.acc2sPsnr >= 40 ? "40 dB reachable" : "40 dB not reached") << " |\n";
  }
  double horizon = paperHorizonMs(rows, t, info);
  bool anyRatio = false, allMet = true;
  std::string worst;
  for (const EqualErrorLevel& e : t.equalError) {
    if (e.best.empty()) continue;
    double r = std::isinf(e.paperMs) ? horizon / e.bestMs : e.ratio;
    anyRatio = true;
    if (r < 10.0) allMet = false;
    worst += (worst.empty() ? "" : ", ") + num(e.psnr, "%.0f") + " dB: " + ratioText(e, horizon);
  }
  if (anyRatio) md << "| equal error: >= 10x less time than paper | " << worst << " | " << verdict(allMet) << " |\n";
  md << "\n### Time to reach a PSNR (accumulating after the camera stops)\n\n";
  md << "Per method the least time over its samples-per-pixel settings: frame time x frames, interpolated between "
        "the measured checkpoints (1 frame, 1, 2, 4, 8 s).\n\n| PSNR |";
  if (!t.equalError.empty())
    for (auto& m : t.equalError[0].timeMs) md << " " << m.first << " |";
  md << " best on-the-fly | paper / best |\n|---|";
  if (!t.equalError.empty())
    for (size_t i = 0; i < t.equalError[0].timeMs.size(); ++i) md << "---|";
  md << "---|---|\n";
  for (const EqualErrorLevel& e : t.equalError) {
    md << "| " << num(e.psnr, "%.0f") << " dB |";
    for (auto& m : e.timeMs) md << " " << ms(m.second) << " |";
    md << " " << (e.best.empty() ? "-" : e.best) << " | " << ratioText(e, horizon) << " |\n";
  }
  md << "\n";
}

void resultsTable(std::ostringstream& md, const std::vector<BenchRow>& rows, const BenchInfo& info,
                  const std::string& scene, const std::string& env) {
  md << "### " << scene << " / " << env << "\n\n";
  md << "| method | spp | ms " << info.primaryW << "x" << info.primaryH << " | fps | ms " << info.secondaryW << "x"
     << info.secondaryH << " | cost ratio | CPU ms | MB | PSNR 1 frame | 1 s | 2 s | 8 s | RMSE |\n";
  md << "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const BenchRow& r : rows) {
    if (r.scene != scene || r.env != env || r.width != info.primaryW || r.height != info.primaryH) continue;
    const BenchRow* s = findRow(rows, scene, env, r.method, r.spp, info.secondaryW, info.secondaryH);
    md << "| " << r.method << " | " << r.spp << " | " << num(r.medianMs, "%.2f") << " | " << num(r.fps(), "%.1f")
       << " | " << (s ? num(s->medianMs, "%.2f") : "-") << " | "
       << (s && s->medianMs > 0 ? num(r.medianMs / s->medianMs, "%.2f") : "-") << " | " << num(r.cpuMs, "%.1f") << " | "
       << num(r.memoryMb, "%.1f") << " | " << num(r.psnr[0], "%.2f") << " | " << num(r.psnr[1], "%.2f") << " | "
       << num(r.psnr[2], "%.2f") << " | " << num(r.psnr[4], "%.2f") << " | " << num(r.rmse, "%.4g") << " |\n";
  }
  md << "\n";
}

}  // namespace

std::string reportMarkdown(const std::vector<BenchRow>& rows, const BenchInfo& info) {
  std::ostringstream md;
  md << "# diffenv bench (" << info.mode << ")\n\n";
  md << "- machine: " << info.machine << "\n- device: " << info.device << "\n- driver: " << info.driver
     << "\n- threads: " << info.threads << "\n- " << info.version << "\n- started: " << info.started << ", took "
     << num(info.durationS / 60.0, "%.1f") << " min\n- load average (1, 5, 15 min): " << info.loadStart
     << " at the start, " << info.loadEnd << " at the end\n- command: `" << info.command << "`\n";
  if (!rows.empty())
    md << "- reference: " << rows[0].refWidth << "x" << rows[0].refHeight << ", quadrature density "
       << rows[0].refDensity << "; accumulation capped at " << info.frameCap << " frames\n";
  md << "\n";
  targetsSection(md, rows, info);
  if (!info.pyramids.empty()) {
    md << "## Pyramid builds (prefiltered)\n\nEach from scratch: the levels the scene shows (one per roughness value, "
          "a few spaced by their error for a roughness texture), wall time of the whole build (spectra, plan, levels, "
          "upload) and as a multiple of the mirror frame ("
       << ms(info.mirrorMs) << " at " << info.primaryW << "x" << info.primaryH
       << ", measured in this run).\n\n| scene | environment | size | levels | atlas | MB | nodes | "
          "levels' own ms | wall | x mirror | the levels |\n|---|---|---|---:|---|---:|---:|---:|---:|---:|---|\n";
    for (const auto& p : info.pyramids)
      md << "| " << p.scene << " | " << p.env << " | " << p.envW << "x" << p.envH << " | " << p.levels << " | "
         << p.atlasW << "x" << p.atlasH << " | " << num(p.mb, "%.1f") << " | " << num(p.nodes / 1e3, "%.1f") << " k | "
         << ms(p.buildMs) << " | " << ms(p.wallMs) << " | "
         << (info.mirrorMs > 0 ? num(p.wallMs / info.mirrorMs, "%.1f") : std::string("-")) << " | " << p.detail
         << " |\n";
    md << "\n";
  }
  if (!info.clamps.empty()) {
    md << "## Luminance clamp (`--luminance-clamp L`), default scene\n\n"
          "Each cone sample's luminance is capped at L (here a multiple of the environment's mean luminance) before averaging. Bias: the clamped expectation (CPU, exact) "
          "against the unclamped ground truth; a PSNR of inf means no sample ever reaches L. Beside it, the clamped and the "
          "unclamped estimator against the unclamped ground truth, after 1 frame and after the frames that fit in 2 s at "
       << info.primaryW << "x" << info.primaryH
       << ".\n\n"
          "| environment | estimator | L (x mean luminance) | bias PSNR | clamped 1 frame | clamped 2 s | unclamped 1 frame | unclamped 2 s | frames in 2 s |\n"
          "|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& c : info.clamps)
      md << "| " << c.env << " | " << c.method << " " << c.spp << " spp | " << num(c.clamp, "%.3g") << " ("
         << num(c.multipleOfMean, "%g") << "x) | "
         << (std::isfinite(c.biasPsnr) ? num(c.biasPsnr, "%.2f") + " dB" : std::string("inf")) << " | "
         << num(c.psnr1, "%.2f") << " | " << num(c.psnr2s, "%.2f") << " | " << num(c.plainPsnr1, "%.2f") << " | "
         << num(c.plainPsnr2s, "%.2f") << " | " << c.frames2s << " |\n";
    md << "\n";
  }
  md << "## Scenes and environments\n\n";
  for (const auto& s : info.scenes) md << "- `" << s.name << "`: " << s.description << "\n";
  for (const auto& e : info.envs)
    md << "- `" << e.name << "`: " << e.source << " (" << e.width << "x" << e.height << ")\n";
  md << "\n## Results\n\nFrame times are medians of GPU timestamps; cost ratio = time at " << info.primaryW << "x"
     << info.primaryH << " / time at " << info.secondaryW << "x" << info.secondaryH
     << " (4x the pixels). CPU ms: process CPU time per frame at " << info.primaryW << "x" << info.primaryH
     << " (all threads; on a software rasteriser that is the frame's work, and CPU ms / threads estimates the frame time "
        "on an otherwise idle machine). PSNR after 1/2/8 s: the running mean of the frames that fit in that time at "
     << info.primaryW << "x" << info.primaryH << ", rendered at the reference size.\n\n";
  for (const auto& s : info.scenes)
    for (const auto& e : info.envs) resultsTable(md, rows, info, s.name, e.name);
  if (!info.notes.empty()) {
    md << "## Notes\n\n";
    for (const std::string& n : info.notes) md << "- " << n << "\n";
  }
  return md.str();
}

std::string summaryText(const std::vector<BenchRow>& rows, const BenchInfo& info) {
  TargetReport t = evaluateTargets(rows, info, kLevels);
  std::ostringstream s;
  s << "bench: " << rows.size() << " rows in " << num(info.durationS, "%.0f") << " s on " << info.device << " ("
    << info.threads << " threads)\n";
  s << "default scene " << t.scene << " / " << t.env << " at " << info.primaryW << "x" << info.primaryH << ":\n";
  if (t.havePrefiltered) {
    s << "  prefiltered: " << num(t.preFps, "%.1f") << " fps (target 60), first frame " << num(t.prePsnr, "%.2f")
      << " dB (target 45; worst " << num(t.prePsnrMin, "%.2f") << " dB), 2 s " << num(t.prePsnr2s, "%.2f")
      << " dB (target 50), scene's pyramid " << ms(t.preBuildMs) << "\n";
    if (t.mirrorMs > 0)
      s << "  mirror frame " << ms(t.mirrorMs) << ": prefiltered frame " << num(t.preMs / t.mirrorMs, "%.2f")
        << "x (target 1.1x), default scene's pyramid " << num(t.defaultBuildMs / t.mirrorMs, "%.1f") << "x (target 25x)"
        << (t.allBuildMs > 0 ? ", all t " + num(t.allBuildMs / t.mirrorMs, "%.1f") + "x (target 100x)" : "") << "\n";
  }
  if (t.haveOnTheFly)
    s << "  best on-the-fly: " << t.otfMethod << " " << t.otfSpp << " spp, " << num(t.otfFps, "%.1f")
      << " fps (target 30), " << num(t.otfPsnr2s, "%.2f") << " dB after 2 s (target 40)\n";
  double horizon = paperHorizonMs(rows, t, info);
  for (const EqualErrorLevel& e : t.equalError)
    if (!e.best.empty())
      s << "  " << num(e.psnr, "%.0f") << " dB: " << e.best << " " << ms(e.bestMs) << ", paper " << ms(e.paperMs)
        << ": " << ratioText(e, horizon) << " (target 10x)\n";
  return s.str();
}

}  // namespace diffenv
