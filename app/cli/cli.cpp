// cli.cpp — the diffenv command line: flags with CLI11, dispatch, and the mapping of failures to exit codes.
#include "app/cli/cli.h"

#include <cstdio>
#include <exception>
#include <new>

#include <CLI/CLI.hpp>

#include "app/bench/bench.h"
#include "app/cli/commands.h"
#include "app/demo/demo.h"
#include "app/viewer/viewer.h"
#include "renderer/core/result.h"
#include "renderer/vk/check.h"
#include "renderer/vk/context.h"

namespace diffenv {

namespace {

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

}  // namespace

int runCli(int argc, char** argv) {
  CLI::App app{"diffenv — real-time Diffused Environment Mapping (Hirokawa & Ikedo) on Vulkan"};
  app.set_version_flag("--version", "diffenv 0.1.0");
  app.require_subcommand(0, 1);

  RenderOptions render;
  CLI::App* renderCmd = app.add_subcommand("render", "render a scene headless to a PNG (tone-mapped) or EXR (linear)");
  addSceneOptions(*renderCmd, render.scene);
  renderCmd->add_option("-o,--output", render.output, "output .png or .exr")->required();
  renderCmd->add_option("--frames", render.frames, "frames accumulated into a running mean (default 1)");
  renderCmd->add_flag("--time", render.time, "print the median GPU frame time in ms");
  renderCmd->add_option("--device", render.device, "Vulkan device index (see `diffenv devices`)");
  renderCmd->add_flag("--exr-float", render.exrFloat, "write 32-bit float EXR instead of half");

  ReferenceCommandOptions ref;
  CLI::App* refCmd =
      app.add_subcommand("reference", "compute the exact expectation of the paper's kernel per pixel on the CPU");
  addSceneOptions(*refCmd, ref.scene);
  refCmd->add_option("-o,--output", ref.output, "output .exr (or .png)")->required();
  refCmd->add_option("--threads", ref.threads, "worker threads (default: all cores)");
  refCmd->add_option("--density", ref.density, "quadrature nodes per texel spacing (default 2)");
  refCmd->add_flag("--exr-float", ref.exrFloat, "write 32-bit float EXR instead of half");

  CompareOptions cmp;
  CLI::App* cmpCmd = app.add_subcommand("compare", "print RMSE (linear) and PSNR (tone-mapped) between two images");
  cmpCmd->add_option("a", cmp.a, "first image")->required();
  cmpCmd->add_option("b", cmp.b, "second image")->required();
  cmpCmd->add_option("--exposure", cmp.display.exposure, "exposure in EV for the tone mapping (default 0)");
  cmpCmd->add_option("--tonemap", cmp.display.tonemap, "aces (default), reinhard or clamp");

  CLI::App* devCmd = app.add_subcommand("devices", "list Vulkan devices and their drivers");

  BenchOptions bench;
  CLI::App* benchCmd = app.add_subcommand("bench",
                                          "benchmark every method x samples per pixel x scene x environment: "
                                          "frame time, memory, error against the CPU ground truth");
  benchCmd->add_option("-o,--output", bench.outDir, "output folder: results.csv, report.md, pareto.png, refs/")
      ->required();
  benchCmd->add_option("--env", bench.envs,
                       "an HDR environment file, repeatable (the built-in one is always included)");
  benchCmd->add_option("--model", bench.model, "a .gltf/.glb with a metallicRoughness texture (the 'textured' scene)");
  benchCmd->add_flag("--quick", bench.quick, "CI smoke run: spp 1,16, 3 frames, 160x90 reference (< 5 min on 2 cores)");
  benchCmd->add_option("--methods", bench.methods, "comma-separated subset of paper,stratified,filtered,prefiltered");
  benchCmd->add_option("--spp", bench.spp, "comma-separated samples per pixel (default 1,2,4,...,256)");
  benchCmd->add_option("--frames", bench.frames, "timed frames per run, at least (default 5; quick 3)");
  benchCmd->add_option("--scenes", bench.scenes, "comma-separated subset of sphere-checker,fig6,textured");
  benchCmd->add_option("--ref-size", bench.refSize, "reference size WxH (default 320x180; quick 160x90)");
  benchCmd->add_option("--ref-density", bench.refDensity, "reference quadrature density (default 1; quick 0.5)");
  benchCmd->add_option("--device", bench.device, "Vulkan device index (see `diffenv devices`)");
  benchCmd->add_option("--pyramid", bench.pyramid, "prefiltered: the pyramid's quality, as for render (nodes=N,...)");
  benchCmd->add_flag("--force", bench.force, "replace an existing results.csv in the output folder");

  // No subcommand: the interactive viewer, with the same scene flags (they override the settings file).
  ViewerOptions viewer;
  addSceneOptions(app, viewer.scene);
  app.add_option("--device", viewer.device, "Vulkan device index (see `diffenv devices`)");
  app.add_option("--frames", viewer.frames, "viewer: stop accumulating after K frames (default 4096)");
  app.add_option("--screenshot", viewer.screenshot,
                 "viewer: write the image (.exr linear, .png tone-mapped) once --frames are accumulated");
  app.add_flag("--quit-after-screenshot", viewer.quitAfterScreenshot, "viewer: exit after --screenshot is written");
  app.add_option("--settings", viewer.settingsPath,
                 "viewer: settings file (default $XDG_CONFIG_HOME/diffenv/viewer.json)");
  app.add_flag("--no-settings", viewer.noSettings, "viewer: neither read nor write the settings file");
  app.add_flag("--print-settings", viewer.printSettings, "viewer: print the effective settings as JSON and exit");
  app.add_option("--shader-dir", viewer.shaderDir,
                 "viewer: hot-reload shaders from this folder (default: the source tree's)");
  app.add_flag("--no-hot-reload", viewer.noHotReload, "viewer: do not watch the shader folder");
  app.add_flag("--vsync", viewer.vsync, "viewer: FIFO presentation instead of mailbox/immediate");
  app.add_flag("--hide-panel", viewer.hidePanel, "viewer: start with the panel hidden (H toggles it)");
  app.add_flag("-v,--verbose", viewer.verbose, "viewer: status lines on stderr");
  addDemoOptions(app,
                 viewer.demo);  // --demo [--headless --fps F -o DIR --video FILE --timeline FILE ...] (app/demo/demo.h)

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::printf("%s", app.help().c_str());
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::printf("%s", app.help("", CLI::AppFormatMode::All).c_str());
    return 0;
  } catch (const CLI::CallForVersion&) {
    std::printf("diffenv 0.1.0\n");
    return 0;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "diffenv: error: %s (see diffenv --help)\n", e.what());
    return 2;
  }

  if (renderCmd->parsed()) return guarded([&] { return runRender(render); });
  if (refCmd->parsed()) return guarded([&] { return runReference(ref); });
  if (cmpCmd->parsed()) return guarded([&] { return runCompare(cmp); });
  if (devCmd->parsed()) return guarded([&] { return runDevices(); });
  if (benchCmd->parsed()) {
    for (int i = 0; i < argc; ++i) {
      std::string a = argv[i];
      bool quote = a.empty() || a.find_first_of(" \t'\"$") != std::string::npos;
      bench.commandLine += (i ? " " : "") + (quote ? "'" + a + "'" : a);
    }
    return guarded([&] { return runBench(bench); });
  }
  for (const char* name :
       {"scene", "--env", "--size", "--roughness", "--checker", "--checker-scale", "--camera", "--exposure",
        "--tonemap", "--method", "--samples", "--seed", "--no-background", "--luminance-clamp"})
    if (CLI::Option* opt = app.get_option_no_throw(name); opt && opt->count() > 0) viewer.given.insert(name);
  return guarded([&] { return runViewer(viewer); });
}

}  // namespace diffenv
