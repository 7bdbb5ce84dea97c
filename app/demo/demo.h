// demo.h — `diffenv --demo`: the presentation loop, in the viewer or headless to numbered PNG frames / a video.
//
// Both play the same timeline (app/demo/timeline.h). Headless, frame i shows time i / fps, each the mean
// of `accumulate` renderer frames with the timeline's seed, captions drawn on the CPU (app/cli/text_overlay.h):
// the same bytes on every run.
#pragma once
#include <cstdint>
#include <set>
#include <string>

#include <CLI/CLI.hpp>

#include "app/cli/scene_options.h"

namespace diffenv {

struct DemoOptions {
  bool enabled = false;     // --demo
  bool headless = false;    // --headless: no window, frames to -o DIR and/or --video FILE
  double fps = -1.0;        // --fps (not given: 30)
  std::string outDir;       // -o DIR: frame_00000.png ...
  std::string video;        // --video FILE: through ffmpeg, if on PATH
  std::string timeline;     // --timeline FILE ("": the shipped assets/demo/timeline.json)
  bool force = false;       // --force: replace the frame_*.png already in DIR
  uint32_t accumulate = 0;  // --accumulate K: renderer frames averaged per output frame (0: 1)
};

inline constexpr double kDefaultDemoFps = 30.0;

// Adds --demo, --headless, --fps, -o, --video, --timeline, --force, --accumulate to the viewer's command line.
void addDemoOptions(CLI::App& app, DemoOptions& o);

// Throws InputError when a demo flag is used without --demo, or with a bad value.
void checkDemoOptions(const DemoOptions& o);

// The timeline file the demo plays.
std::string demoTimelinePath(const DemoOptions& o);

// What `diffenv --demo --headless ...` takes from the command line (the viewer's, without a window).
struct HeadlessDemoOptions {
  SceneOptions scene;
  std::set<std::string> given;  // scene flags given on the command line (--size: else the demo's 1280x720)
  uint32_t frames = 0;          // output frames (0: one loop of the timeline)
  int device = -1;
  DemoOptions demo;
};

// Returns the exit code; throws InputError (exit 2) for bad flags, files, or a missing ffmpeg.
int runDemoHeadless(const HeadlessDemoOptions& o);

}  // namespace diffenv
