// dispatch.cpp — the diffenv command line: flags with CLI11, dispatch, and the mapping of failures to exit codes.
#include "app/main/dispatch.h"

#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <new>

#include <CLI/CLI.hpp>

#include "app/bench/bench.h"
#include "app/cli/commands.h"
#include "app/cli/recipe.h"
#include "app/cli/settings_table.h"
#include "app/demo/demo.h"
#include "app/demo/player.h"
#include "app/viewer/viewer.h"
#include "renderer/core/result.h"
#include "renderer/vk/check.h"
#include "renderer/vk/context.h"

namespace diffenv {

namespace {

const std::string kVersion = std::string("diffenv ") + DIFFENV_VERSION;

// Exit codes: 0 success, 2 bad usage or bad input, 1 anything else.
int guarded(const std::function<int()>& run) {
  try {
    int code = run();
    if (code == 0 && validationRequested() && validationMessageCount() > 0) {
      std::fprintf(stderr, "diffenv: %d Vulkan validation message(s)\n", validationMessageCount());
      return 1;
    }
    return code;
  } catch (const InputError& e) {
    std::fprintf(stderr, "diffenv: error: %s\n", e.message.c_str());
    return 2;
  } catch (const VulkanError& e) {
    std::fprintf(stderr, "diffenv: Vulkan error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "diffenv: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "diffenv: error: %s\n", e.what());
    return 1;
  }
}

// Every command's options, filled by the parse.
struct Commands {
  RenderOptions render;
  ReferenceCommandOptions ref;
  CompareOptions cmp;
  BenchOptions bench;
  ViewerOptions viewer;  // no subcommand: the viewer, or the demo (headless or in the viewer)
  DemoOptions demo;      // --demo and its flags
  CLI::App *renderCmd = nullptr, *refCmd = nullptr, *cmpCmd = nullptr, *devCmd = nullptr, *benchCmd = nullptr;
};

void addRender(CLI::App& app, Commands& c) {
  RenderOptions& o = c.render;
  c.renderCmd = app.add_subcommand("render", "render a scene headless to a PNG (tone-mapped) or EXR (linear)");
  addSceneOptions(*c.renderCmd, o.scene, kRender);
  c.renderCmd->add_option("-o,--output", o.output, "output .png or .exr")->required();
  c.renderCmd->add_option("--frames", o.frames, "frames accumulated into a running mean (default 1)")
      ->check(CLI::Range(1u, 10000000u));
  c.renderCmd->add_flag("--time", o.time, "print the median GPU frame time in ms");
  c.renderCmd->add_option("--device", o.device, "Vulkan device index (see `diffenv devices`)");
  c.renderCmd->add_flag("--exr-float", o.exrFloat, "write 32-bit float EXR instead of half");
  c.renderCmd->add_option("--settings", o.settingsFile,
                          "a viewer screenshot's .json (or the viewer's settings file): render that image again; "
                          "flags given override it");
  c.renderCmd
      ->add_option("--turntable", o.turntable,
                   "N frames of one 360-degree orbit about the model (yaw +360/N each, from the camera's), -o a "
                   "pattern such as 'frames/frame_{:04d}.png' (its folder is created)")
      ->check(CLI::Range(1u, 100000u));
  c.renderCmd->add_option("--video", o.video, "with --turntable: also an .mp4 (or any ffmpeg format) via ffmpeg");
  c.renderCmd->add_option("--fps", o.fps, "with --video: frames per second (default 30)")
      ->check(CLI::Range(1.0, 240.0));
  c.renderCmd
      ->add_option("--scale", o.scale,
                   "K times the size (--size or the recipe's) per side, the same framing: a larger render, not an "
                   "upscale (default 1)")
      ->check(CLI::Range(1u, 16u));
}

// render --settings FILE: the file's values for every flag the user did not give.
void applyRenderSettings(const CLI::App& renderCmd, RenderOptions& o) {
  if (o.settingsFile.empty()) return;
  std::set<std::string> given = givenSceneFlags(renderCmd);
  if (renderCmd.count("--frames") > 0) given.insert("--frames");
  applyRecipe(loadRecipe(o.settingsFile), given, o.scene, o.frames, o.camera);
}

void addReference(CLI::App& app, Commands& c) {
  ReferenceCommandOptions& o = c.ref;
  c.refCmd =
      app.add_subcommand("reference", "compute the exact expectation of the paper's kernel per pixel on the CPU");
  addSceneOptions(*c.refCmd, o.scene, kReference);
  c.refCmd->add_option("-o,--output", o.output, "output .exr (or .png)")->required();
  c.refCmd->add_option("--threads", o.threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  c.refCmd->add_option("--density", o.density, "quadrature nodes per texel spacing (default 2)");
  c.refCmd
      ->add_option("--subpixel-bits", o.subPixelBits,
                   "the GPU's sub-pixel precision to mirror (VkPhysicalDeviceLimits::subPixelPrecisionBits; default "
                   "8, lavapipe's; diffenv devices prints it)")
      ->check(CLI::Range(0, 16));
  c.refCmd->add_flag("--exr-float", o.exrFloat, "write 32-bit float EXR instead of half");
}

void addCompare(CLI::App& app, Commands& c) {
  CompareOptions& o = c.cmp;
  c.cmpCmd = app.add_subcommand("compare", "print RMSE (linear) and PSNR (tone-mapped) between two images");
  c.cmpCmd->add_option("a", o.a, "first image")->required();
  c.cmpCmd->add_option("b", o.b, "second image")->required();
  addSettingFlags(*c.cmpCmd, o.settings, kCompare, "");  // --exposure, --tonemap
  c.cmpCmd->add_option("--min-psnr", o.minPsnr, "fail (exit 1, a FAIL: line) when the PSNR in dB is below P")
      ->check(CLI::Range(0.0, 1000.0));
  c.cmpCmd->add_option("--max-rmse", o.maxRmse, "fail (exit 1, a FAIL: line) when the linear RMSE is above R")
      ->check(CLI::Range(0.0, 1.0e6));
  c.cmpCmd->add_option("--diff", o.diff, "write a false-colour map of the per-pixel error, with its scale (.png)");
  c.cmpCmd
      ->add_option("--diff-scale", o.diffScale, "the error at the top of the --diff colour bar (default: the largest)")
      ->check(CLI::Validator(
          [](std::string& v) {
            double d = 0.0;
            return CLI::detail::lexical_cast(v, d) && d > 0.0 && std::isfinite(d) ? std::string()
                                                                                  : "must be a number > 0, got " + v;
          },
          "POSITIVE"));
}

// No subcommand: the interactive viewer, with the same scene flags (they override the settings file).
void addViewer(CLI::App& app, Commands& c) {
  ViewerOptions& o = c.viewer;
  addSceneOptions(app, o.scene, kViewer);  // and the viewer's settings: --hide-panel, --no-frame-budget, ...
  app.add_option("--device", o.device, "Vulkan device index (see `diffenv devices`)");
  app.add_option("--frames", o.frames, "viewer: stop accumulating after K frames (default 4096)")
      ->check(CLI::Range(0u, 10000000u));
  app.add_option("--screenshot", o.screenshot,
                 "viewer: write the image (.exr linear, .png tone-mapped) once --frames are accumulated");
  app.add_flag("--quit-after-screenshot", o.quitAfterScreenshot, "viewer: exit after --screenshot is written");
  app.add_option("--settings", o.settingsPath, "viewer: settings file (default $XDG_CONFIG_HOME/diffenv/viewer.json)");
  app.add_flag("--no-settings", o.noSettings, "viewer: neither read nor write the settings file");
  app.add_flag("--print-settings", o.printSettings, "viewer: print the effective settings as JSON and exit");
  app.add_option("--shader-dir", o.shaderDir,
                 "viewer: hot-reload shaders from this folder (default: the source tree's)");
  app.add_flag("--no-hot-reload", o.noHotReload, "viewer: do not watch the shader folder");
  app.add_flag("--vsync", o.vsync, "viewer: FIFO presentation instead of mailbox/immediate");
  app.add_flag("-v,--verbose", o.verbose, "viewer: status lines on stderr");
  app.add_option("--frame-target", o.frameTargetText,
                 "viewer: the frame budget's target interval in ms while the view moves (default 33; "
                 "--benchmark-interaction also takes `mirror`: the mirror frame measured first)");
  app.add_flag("--benchmark-interaction", o.benchmark,
               "viewer: play a fixed input script (orbit, slider sweep, still, checker) and write -o DIR/frames.csv "
               "and summary.json; exits 0");
  app.add_flag("--quick", o.benchmarkQuick, "benchmark-interaction: the script at a fifth of its length");
  addDemoOptions(app, c.demo);  // --demo [--headless --fps F -o DIR --video FILE --timeline FILE ...] (app/demo/demo.h)
}

// The command line as the bench's report quotes it.
std::string quotedCommandLine(int argc, char** argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    std::string a = argv[i];
    bool quote = a.empty() || a.find_first_of(" \t'\"$") != std::string::npos;
    line += (i ? " " : "") + (quote ? "'" + a + "'" : a);
  }
  return line;
}

// After a successful parse: the one command it names.
int dispatch(const CLI::App& app, Commands& c, int argc, char** argv) {
  if (c.renderCmd->parsed())
    return guarded([&] {
      applyRenderSettings(*c.renderCmd, c.render);
      return runRender(c.render);
    });
  if (c.refCmd->parsed()) return guarded([&] { return runReference(c.ref); });
  if (c.cmpCmd->parsed()) return guarded([&] { return runCompare(c.cmp); });
  if (c.devCmd->parsed()) return guarded([&] { return runDevices(); });
  if (c.benchCmd->parsed()) {
    c.bench.commandLine = quotedCommandLine(argc, argv);
    return guarded([&] { return runBench(c.bench); });
  }
  ViewerOptions& v = c.viewer;
  v.given = givenSceneFlags(app);
  DemoOptions& d = c.demo;
  if (v.benchmark) {  // -o is shared with --demo --headless: here it names the benchmark's folder
    v.benchmarkDir = d.outDir;
    d.outDir.clear();
  }
  return guarded([&] {
    checkDemoOptions(d);
    if (!d.enabled) return runViewer(v);
    if (v.benchmark) throw InputError{"--benchmark-interaction and --demo cannot be combined"};
    if (d.headless) return runDemoHeadless({v.scene, v.given, v.frames, v.device, d});   // no window
    const std::unique_ptr<ViewerDriver> demo = createDemoPlayer(d, v.scene.values.env);  // the demo drives the viewer
    return runViewer(v, demo.get());
  });
}

}  // namespace

int runCli(int argc, char** argv) {
  CLI::App app{"diffenv — real-time Diffused Environment Mapping (Hirokawa & Ikedo) on Vulkan"};
  app.set_version_flag("--version", kVersion);
  app.require_subcommand(0, 1);
  Commands c;
  addRender(app, c);
  addReference(app, c);
  addCompare(app, c);
  c.devCmd = app.add_subcommand("devices", "list Vulkan devices and their drivers");
  c.benchCmd = addBenchCommand(app, c.bench);
  addViewer(app, c);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::printf("%s", app.help().c_str());
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::printf("%s", app.help("", CLI::AppFormatMode::All).c_str());
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::printf("%s\n", kVersion.c_str());
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "diffenv: error: %s (see diffenv --help)\n", e.what());
    return 2;
  }
  return dispatch(app, c, argc, argv);
}

}  // namespace diffenv
