// cli.cpp — the diffenv command line: flags with CLI11, dispatch, and the mapping of failures to exit codes.
#include "app/cli.h"

#include <cstdio>
#include <exception>
#include <new>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "renderer/context.h"
#include "renderer/result.h"
#include "renderer/vk_check.h"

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
  CLI::App* refCmd = app.add_subcommand("reference", "compute the exact expectation of the paper's kernel per pixel on the CPU");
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
  std::fprintf(stderr, "diffenv: the interactive viewer is not built yet; use `diffenv render -o shot.png`\n");
  return 1;
}

}  // namespace diffenv
