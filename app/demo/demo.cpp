// demo.cpp — the demo's flags, caption layout, and the headless run: timeline -> frames -> PNGs / ffmpeg.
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
#include "app/demo/layout.h"
#include "app/demo/timeline.h"
#include "app/viewer/viewer.h"
#include "renderer/core/result.h"
#include "renderer/gpu/renderer.h"
#include "renderer/io/image_io.h"
#include "renderer/vk/context.h"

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

std::string findOnPath(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::string list(path);
  for (size_t start = 0; start <= list.size();) {
    size_t end = std::min(list.find(':', start), list.size());
    std::string dir = end > start ? list.substr(start, end - start) : ".";
    fs::path candidate = fs::path(dir) / program;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) return candidate.string();
    start = end + 1;
  }
  return {};
}

std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// The output folder: new, or empty; with --force the frame_*.png already there are removed (nothing else).
void prepareFrameDir(const std::string& dir, bool force) {
  std::error_code ec;
  fs::path p(dir);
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
  fs::path parent = p.parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw InputError{"-o: " + dir + ": folder " + parent.string() + " does not exist"};
  if (!fs::create_directory(p, ec) && ec)
    throw InputError{"-o: " + dir + ": cannot create the folder (" + ec.message() + ")"};
}

// ffmpeg reading raw RGB frames on stdin, writing a temporary file beside the video, renamed at the end.
struct VideoPipe {
  FILE* pipe = nullptr;
  std::string temp, dest;
  void (*oldSigpipe)(int) = SIG_DFL;
};

VideoPipe openVideo(const std::string& ffmpeg, const std::string& file, uint32_t w, uint32_t h, double fps) {
  VideoPipe v;
  v.dest = file;
  fs::path d(file);
  v.temp = (d.parent_path() / ("." + d.stem().string() + ".tmp" + std::to_string(::getpid()) + d.extension().string()))
               .string();
  char rate[32];
  std::snprintf(rate, sizeof(rate), "%.6g", fps);
  std::string cmd = shellQuote(ffmpeg) + " -hide_banner -loglevel error -nostdin -y -f rawvideo -pix_fmt rgb24 -s " +
                    std::to_string(w) + "x" + std::to_string(h) + " -r " + rate +
                    " -i - -vf 'scale=trunc(iw/2)*2:trunc(ih/2)*2' -pix_fmt yuv420p " + shellQuote(v.temp);
  v.oldSigpipe = std::signal(SIGPIPE, SIG_IGN);  // a dying ffmpeg is an error message, not a killed diffenv
  v.pipe = ::popen(cmd.c_str(), "w");
  if (!v.pipe) {
    std::signal(SIGPIPE, v.oldSigpipe);
    throw std::runtime_error("cannot start ffmpeg");
  }
  return v;
}

void closeVideo(VideoPipe& v, bool ok) {
  if (!v.pipe) return;
  int status = ::pclose(v.pipe);
  v.pipe = nullptr;
  std::signal(SIGPIPE, v.oldSigpipe);
  std::error_code ec;
  if (!ok) {
    fs::remove(v.temp, ec);
    return;
  }
  if (status != 0) {
    fs::remove(v.temp, ec);
    throw std::runtime_error("ffmpeg failed writing " + v.dest + " (exit status " + std::to_string(status) + ")");
  }
  fs::rename(v.temp, v.dest, ec);
  if (ec) throw std::runtime_error(v.dest + ": cannot move the video into place (" + ec.message() + ")");
}

void writeVideoFrame(VideoPipe& v, const ImageRGBA& img, const DisplaySettings& display) {
  std::vector<unsigned char> rgba = toDisplay8(img, display);
  std::vector<unsigned char> rgb(size_t(img.width) * img.height * 3);
  for (size_t i = 0, n = size_t(img.width) * img.height; i < n; ++i)
    for (int c = 0; c < 3; ++c) rgb[i * 3 + c] = rgba[i * 4 + c];
  if (std::fwrite(rgb.data(), 1, rgb.size(), v.pipe) != rgb.size())
    throw std::runtime_error("ffmpeg stopped reading frames (see its message above)");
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

int runDemoHeadless(const ViewerOptions& o) {
  const DemoOptions& d = o.demo;
  checkDemoOptions(d);
  if (d.outDir.empty() && d.video.empty())
    throw InputError{"--demo --headless needs -o DIR (PNG frames) and/or --video FILE"};
  const DemoTimeline tl = loadTimeline(demoTimelinePath(d));
  const double fps = d.fps > 0.0 ? d.fps : kDefaultDemoFps;
  const uint32_t accumulate = std::max(1u, d.accumulate);
  if (o.frames > kMaxDemoFrames) throw InputError{"--frames: must be at most " + std::to_string(kMaxDemoFrames)};
  const uint32_t frames = o.frames ? o.frames : uint32_t(std::max(1.0, std::ceil(tl.duration() * fps - 1e-9)));

  // The size: --size, a named scene's own, else 1280x720.
  SceneOptions so = o.scene;
  if (!o.given.count("--size") && so.size == SceneOptions{}.size) so.size = kDemoHeadlessSize;
  const Size size = parseSize(so.size);
  const ShadingSettings base = shadingFrom(so);
  const DisplaySettings display = displayFrom(so);
  std::string ffmpeg;
  if (!d.video.empty()) {
    ffmpeg = findOnPath("ffmpeg");
    if (ffmpeg.empty())
      throw InputError{
          "--video: ffmpeg is not on PATH (install it, e.g. apt-get install ffmpeg, or write PNG frames with -o DIR)"};
    fs::path parent = fs::path(d.video).parent_path();
    std::error_code ec;
    if (!parent.empty() && !fs::is_directory(parent, ec))
      throw InputError{"--video: " + d.video + ": folder " + parent.string() + " does not exist"};
    if (fs::is_directory(d.video, ec)) throw InputError{"--video: " + d.video + " is a folder"};
  }
  const Scene scene = loadSceneOption(so.scene);
  const OrbitCamera home = cameraFrom(so, scene);
  const std::vector<KnownEnv> envs = knownEnvironments(so.env);
  std::map<std::string, Environment> cache;  // by spec, loaded on first use
  auto environment = [&](const KnownEnv& k) -> const Environment& {
    auto it = cache.find(k.spec);
    if (it == cache.end()) it = cache.emplace(k.spec, loadEnvironmentOption(k.spec)).first;
    return it->second;
  };
  if (!so.env.empty()) {  // a bad --env fails now, not minutes in (knownEnvironments lists it by its stem)
    KnownEnv user{so.env, so.env};
    const std::string stem = so.env == "builtin" ? "builtin" : fs::path(so.env).stem().string();
    for (const KnownEnv& k : envs)
      if (k.name == stem) user = k;
    environment(user);
  }
  if (!d.outDir.empty()) prepareFrameDir(d.outDir, d.force);

  ContextOptions co;
  co.deviceIndex = o.device;
  co.validation = validationRequested();
  VulkanContext ctx = createContext(co);
  VideoPipe video;
  try {
    Renderer r = createRenderer(ctx, size.width, size.height);
    try {
      r.pyramidQuality = pyramidFrom(so);
      setScene(r, scene);
      std::string shownEnv;
      const bool tty = isatty(fileno(stderr));
      int lastTenth = -1;
      if (!ffmpeg.empty()) video = openVideo(ffmpeg, d.video, size.width, size.height, fps);
      for (uint32_t i = 0; i < frames; ++i) {
        const DemoFrame f = evaluateTimeline(tl, envs, so.env, double(i) / fps);
        if (f.env.spec != shownEnv) {
          setEnvironment(r, environment(f.env));
          shownEnv = f.env.spec;
        }
        ShadingSettings sh = applyDemoShading(base, f.shading);
        OrbitCamera cam = home;
        cam.yawDeg = home.yawDeg + f.yawDeg;
        FrameInputs in{cameraMatrices(cam, int(size.width), int(size.height)), sh};
        if (sh.method == DE_METHOD_PREFILTERED) {  // every frame exact: its levels built first
          requestPyramid(r, pyramidNeedsFor(r, sh));
          stepPyramid(r, -1.0);
        }
        renderFrames(r, in, accumulate);
        ImageRGBA img = readbackTarget(r);
        drawDemoCaptions(img, display, demoCaption(f, fps, accumulate));
        if (!d.outDir.empty()) {
          WriteOptions wo;
          wo.display = display;
          Result<bool> w = writeImage(framePath(d.outDir, i), img, wo);
          if (!w) throw InputError{w.error()};
        }
        if (video.pipe) writeVideoFrame(video, img, display);
        int tenth = int((i + 1) * 10ull / frames);
        if (tty) {
          std::fprintf(stderr, "\rdemo: frame %u/%u", i + 1, frames);
        } else if (tenth != lastTenth) {
          std::fprintf(stderr, "demo: %d%% (%u/%u frames)\n", tenth * 10, i + 1, frames);
        }
        lastTenth = tenth;
      }
      if (tty) std::fprintf(stderr, "\n");
      closeVideo(video, true);
    } catch (...) {
      destroyRenderer(r);
      throw;
    }
    destroyRenderer(r);
  } catch (...) {
    closeVideo(video, false);
    destroyContext(ctx);
    throw;
  }
  destroyContext(ctx);
  if (!d.outDir.empty()) std::printf("%u frames in %s\n", frames, d.outDir.c_str());
  if (!d.video.empty()) std::printf("video: %s\n", d.video.c_str());
  return 0;
}

}  // namespace diffenv
