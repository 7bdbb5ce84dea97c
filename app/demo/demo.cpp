// demo.cpp — the demo's flags, and the headless run: timeline -> frames -> PNGs / ffmpeg.
#include "app/demo/demo.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <regex>

#include "app/cli/commands.h"
#include "app/cli/figures.h"
#include "app/cli/text_overlay.h"
#include "app/cli/video.h"
#include "app/demo/layout.h"
#include "app/demo/timeline.h"
#include "renderer/core/result.h"
#include "renderer/gpu/renderer.h"
#include "renderer/io/image_io.h"
#include "renderer/vk/context.h"
#include "renderer/vk/lifetime.h"

namespace diffenv {

namespace fs = std::filesystem;

namespace {

constexpr uint32_t kMaxDemoFrames = 1000000;

bool isFrameFile(const std::string& name) {
  static const std::regex pattern("frame_[0-9]{5,}\\.png");
  return std::regex_match(name, pattern);
}

std::string framePath(const std::string& dir, uint32_t i) {
  char name[32];
  std::snprintf(name, sizeof(name), "frame_%05u.png", i);
  return (fs::path(dir) / name).string();
}

// The output folder: new (created, with any missing parents), or empty; with --force the frame_*.png
// already there are removed (nothing else).
void prepareFrameDir(const std::string& dir, bool force) {
  std::error_code ec;
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "frames/" is the folder "frames"
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) throw InputError{"-o: " + dir + " exists and is not a folder"};
    size_t entries = 0, frames = 0;
    for (fs::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec)) {
      ++entries;
      frames += isFrameFile(it->path().filename().string());
    }
    if (entries == 0) return;
    if (!force)
      throw InputError{"-o: " + dir + " is not empty (" + std::to_string(entries) + " entries, " +
                       std::to_string(frames) +
                       " frames): use a new or empty folder, or --force to replace its frame_NNNNN.png"};
    for (fs::directory_iterator it(p, ec), end; !ec && it != end; it.increment(ec))
      if (isFrameFile(it->path().filename().string()) && !fs::is_directory(it->path())) fs::remove(it->path(), ec);
    return;
  }
  if (!fs::create_directories(p, ec) && ec)
    throw InputError{"-o: " + dir + ": cannot create the folder (" + ec.message() + ")"};
}

}  // namespace

void addDemoOptions(CLI::App& app, DemoOptions& o) {
  app.add_flag("--demo", o.enabled,
               "presentation loop: auto-orbit, roughness sweep, checker, environments, estimators, "
               "captions; any key or mouse move pauses, Space resumes");
  app.add_flag("--headless", o.headless,
               "demo: no window; frame i at time i/fps to -o DIR (frame_00000.png ...) and/or "
               "--video; --frames N output frames (default: one loop)");
  app.add_option("--fps", o.fps, "demo --headless: frames per second of the timeline (default 30)");
  app.add_option("-o,--output", o.outDir,
                 "demo --headless: folder for the numbered PNG frames (new or empty, or --force)");
  app.add_option("--video", o.video, "demo --headless: encode to this video file with ffmpeg (must be on PATH)");
  app.add_option("--timeline", o.timeline, "demo: timeline JSON (default: assets/demo/timeline.json)");
  app.add_flag("--force", o.force, "demo --headless: replace the frame_NNNNN.png already in the -o folder");
  app.add_option("--accumulate", o.accumulate,
                 "demo --headless: renderer frames averaged per output frame (default 1)");
}

void checkDemoOptions(const DemoOptions& o) {
  if (!o.enabled) {
    const char* flag = o.headless            ? "--headless"
                       : o.fps != -1.0       ? "--fps"
                       : !o.outDir.empty()   ? "-o"
                       : !o.video.empty()    ? "--video"
                       : !o.timeline.empty() ? "--timeline"
                       : o.force             ? "--force"
                       : o.accumulate        ? "--accumulate"
                                             : nullptr;
    if (flag) throw InputError{std::string(flag) + " needs --demo"};
    return;
  }
  if (o.fps != -1.0 && !(std::isfinite(o.fps) && o.fps > 0.0 && o.fps <= 240.0))
    throw InputError{"--fps: must be in (0, 240]"};
  if (o.accumulate > 65536) throw InputError{"--accumulate: must be in 1 .. 65536"};
  if (!o.headless) {
    const char* flag = !o.outDir.empty()  ? "-o"
                       : !o.video.empty() ? "--video"
                       : o.force          ? "--force"
                       : o.accumulate     ? "--accumulate"
                                          : nullptr;
    if (flag) throw InputError{std::string(flag) + " needs --demo --headless"};
  }
}

std::string demoTimelinePath(const DemoOptions& o) { return o.timeline.empty() ? defaultTimelinePath() : o.timeline; }

namespace {

// What a headless run needs, all of it checked before the first frame.
struct HeadlessPlan {
  DemoTimeline timeline;
  SceneOptions scene;  // with the headless default size
  double fps = kDefaultDemoFps;
  uint32_t accumulate = 1;
  uint32_t frames = 0;
  Size size{};
  ShadingSettings base;
  DisplaySettings display;
  std::string ffmpeg;  // "" without --video
  Scene model;
  OrbitCamera home;
  std::vector<KnownEnv> envs;
};

// The environments the timeline shows, loaded on first use and kept (by spec).
struct EnvCache {
  std::map<std::string, Environment> loaded;
  const Environment& get(const KnownEnv& k) {
    auto it = loaded.find(k.spec);
    if (it == loaded.end()) it = loaded.emplace(k.spec, loadEnvironmentOption(k.spec)).first;
    return it->second;
  }
};

HeadlessPlan planHeadlessDemo(const HeadlessDemoOptions& o, EnvCache& envs) {
  const DemoOptions& d = o.demo;
  checkDemoOptions(d);
  if (d.outDir.empty() && d.video.empty())
    throw InputError{"--demo --headless needs -o DIR (PNG frames) and/or --video FILE"};
  HeadlessPlan p;
  p.timeline = loadTimeline(demoTimelinePath(d));
  p.fps = d.fps > 0.0 ? d.fps : kDefaultDemoFps;
  p.accumulate = std::max(1u, d.accumulate);
  if (o.frames > kMaxDemoFrames) throw InputError{"--frames: must be at most " + std::to_string(kMaxDemoFrames)};
  p.frames = o.frames ? o.frames : uint32_t(std::max(1.0, std::ceil(p.timeline.duration() * p.fps - 1e-9)));
  // The size: --size, a named scene's own, else the viewer's default window (1280x720).
  p.scene = o.scene;
  p.size = sizeOf(p.scene.values);
  p.base = p.scene.values.shading;
  p.display = p.scene.values.display;
  if (!d.video.empty()) p.ffmpeg = checkVideoOutput(d.video);
  p.model = loadSceneOption(p.scene.values.model, contentFrom(p.base));
  p.home = cameraFrom(p.scene, p.model, double(p.size.width) / double(p.size.height));
  p.envs = knownEnvironments(p.scene.values.env);
  const std::string& userEnv = p.scene.values.env;
  if (!userEnv.empty()) {  // a bad --env fails now, not minutes in (knownEnvironments lists it by its stem)
    KnownEnv user{userEnv, userEnv};
    const std::string stem = userEnv == "builtin" ? "builtin" : fs::path(userEnv).stem().string();
    for (const KnownEnv& k : p.envs)
      if (k.name == stem) user = k;
    envs.get(user);
  }
  if (!d.outDir.empty()) prepareFrameDir(d.outDir, d.force);
  return p;
}

// Progress on stderr: a rewritten line on a terminal, every tenth otherwise (logs stay short).
struct Progress {
  uint32_t frames;
  bool tty = isatty(fileno(stderr));
  int lastTenth = -1;
  void frameDone(uint32_t i) {
    int tenth = int((i + 1) * 10ull / frames);
    if (tty) std::fprintf(stderr, "\rdemo: frame %u/%u", i + 1, frames);
    else if (tenth != lastTenth) std::fprintf(stderr, "demo: %d%% (%u/%u frames)\n", tenth * 10, i + 1, frames);
    lastTenth = tenth;
  }
  void finished() const {
    if (tty) std::fprintf(stderr, "\n");
  }
};

// Frame i: the timeline at i / fps, `accumulate` renderer frames, captions, then PNG and/or video.
void renderHeadlessDemo(const HeadlessDemoOptions& o, const HeadlessPlan& p, EnvCache& envs) {
  const DemoOptions& d = o.demo;
  ContextOptions co;
  co.deviceIndex = o.device;
  co.validation = validationRequested();
  Owned ctx{createContext(co), destroyContext};
  Owned renderer{createRenderer(*ctx, p.size.width, p.size.height), destroyRenderer};
  Renderer& r = *renderer;
  r.pyramidQuality = pyramidFrom(p.scene);
  setScene(r, p.model);
  // Closed with ok = false on every early exit: a half-written video is removed, not left behind.
  Owned video{VideoPipe{}, [](VideoPipe& v) { closeVideo(v, false); }};
  if (!p.ffmpeg.empty()) *video = openVideo(p.ffmpeg, d.video, p.size.width, p.size.height, p.fps);
  std::string shownEnv;
  Progress progress{p.frames};
  for (uint32_t i = 0; i < p.frames; ++i) {
    const DemoFrame f = evaluateTimeline(p.timeline, p.envs, p.scene.values.env, double(i) / p.fps);
    if (f.env.spec != shownEnv) {
      setEnvironment(r, envs.get(f.env));
      shownEnv = f.env.spec;
    }
    OrbitCamera cam = p.home;
    cam.yawDeg = p.home.yawDeg + f.yawDeg;
    FrameInputs in{cameraMatrices(cam, int(p.size.width), int(p.size.height)), applyDemoShading(p.base, f.shading)};
    if (in.shading.method == DE_METHOD_PREFILTERED) {  // every frame exact: its levels built first
      requestPyramid(r, pyramidNeedsFor(r, in.shading));
      stepPyramid(r, -1.0);
    }
    renderFrames(r, in, p.accumulate);
    ImageRGBA img = readbackTarget(r);
    drawDemoCaptions(img, p.display, demoCaption(f, p.fps, p.accumulate));
    if (!d.outDir.empty()) {
      WriteOptions wo;
      wo.display = p.display;
      Result<bool> w = writeImage(framePath(d.outDir, i), img, wo);
      if (!w) throw InputError{w.error()};
    }
    if (video->pipe) writeVideoFrame(*video, img, p.display);
    progress.frameDone(i);
  }
  progress.finished();
  closeVideo(*video, true);
}

}  // namespace

int runDemoHeadless(const HeadlessDemoOptions& o) {
  EnvCache envs;
  const HeadlessPlan plan = planHeadlessDemo(o, envs);
  renderHeadlessDemo(o, plan, envs);
  if (!o.demo.outDir.empty()) std::printf("%u frames in %s\n", plan.frames, o.demo.outDir.c_str());
  if (!o.demo.video.empty()) std::printf("video: %s\n", o.demo.video.c_str());
  return 0;
}

}  // namespace diffenv
