// viewer.h — the interactive viewer: `diffenv [SCENE] [flags]` opens a window on the scene; a driver
// (app/viewer/driver.h: the demo) may play in it.
#pragma once
#include <cstdint>
#include <optional>
#include <set>
#include <string>

#include "app/cli/scene_options.h"

namespace diffenv {

struct ViewerOptions {
  SceneOptions scene;
  std::set<std::string> given;  // scene flags given on the command line: they override the settings file
  int device = -1;
  uint32_t frames = 0;     // stop accumulating after this many frames (0: kDefaultFrameLimit)
  std::string screenshot;  // write the target here once `frames` (default 1) frames are accumulated
  bool quitAfterScreenshot = false;
  std::string settingsPath;    // "" = defaultSettingsPath()
  bool noSettings = false;     // neither read nor write the settings file
  bool printSettings = false;  // print the effective settings as JSON and exit
  std::string shaderDir;       // hot reload source; "" = DIFFENV_SHADER_DIR when it exists
  bool noHotReload = false;
  bool vsync = false;    // FIFO instead of MAILBOX/IMMEDIATE
  bool verbose = false;  // status lines on stderr (start, swapchain changes, loads)
  // The frame budget's target (app/viewer/budget.h); unset: the settings file's. (--no-frame-budget and
  // --pin-estimator are settings flags: app/cli/settings_table.cpp.)
  std::string frameTargetText;         // --frame-target MS|mirror, parsed by runViewer
  std::optional<float> frameTargetMs;  // --frame-target MS
  // --benchmark-interaction -o DIR: plays a fixed input script in the window and writes DIR/frames.csv
  // and DIR/summary.json (app/viewer/interaction_bench.h); never reads or writes the settings file.
  bool benchmark = false;
  std::string benchmarkDir;
  bool benchmarkQuick = false;     // --quick: the script at a fifth of its length (CI smoke test)
  bool frameTargetMirror = false;  // --frame-target mirror: the target is the mirror frame measured first
};

inline constexpr uint32_t kDefaultFrameLimit = 4096;

struct ViewerDriver;

// Returns the exit code; throws InputError for bad flags or files named on the command line.
// Without a display: one line on stderr and exit code 1. `driver` (the demo), if any, drives the loop.
int runViewer(const ViewerOptions& o, ViewerDriver* driver = nullptr);

}  // namespace diffenv
