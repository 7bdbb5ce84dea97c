// driver.h — the one interface through which another part of diffenv (the demo) drives the viewer's loop:
// before the window opens it adjusts the settings; then, once a frame, it may move the camera, change the
// settings and show an environment, and it adds lines of text over the image. A driven viewer neither reads
// nor writes the settings file, and its kernel views are off.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "app/cli/settings.h"
#include "renderer/core/camera.h"
#include "renderer/io/environment.h"

namespace diffenv {

// The user's input in one frame, as a driver needs it (after the viewer applied it).
struct DriverInput {
  bool space = false;                   // Space pressed
  bool otherKey = false;                // another key pressed, except Esc and F11
  bool moved = false;                   // an orbit, pan or zoom, a camera drag held, a file dropped
  bool hovered = false;                 // the pointer is over the window
  double cursorX = 0.0, cursorY = 0.0;  // where (window pixels), when hovered
};

// What a driver sees and may change in one frame.
struct DriverFrame {
  ViewerSettings& settings;
  OrbitCamera& camera;
  const OrbitCamera& home;     // the camera R returns to
  const std::string& envName;  // the environment shown (title, panel)
  double fps = 0.0;            // measured over the last frames (0: not yet)
  bool verbose = false;        // --verbose: status lines on stderr
  // Puts `env` on the renderer under `name`; throws InputError when the renderer refuses it.
  std::function<void(const Environment& env, const std::string& name)> showEnvironment;
};

// A line of text in a dark box over the image; positions and sizes in framebuffer pixels.
struct OverlayText {
  std::string text;
  int x = 0, y = 0;           // the text's top-left corner
  int pixelSize = 14;         // text_overlay.h's size (textHeight)
  int padding = 0;            // of the box around the text
  int width = 0, height = 0;  // of the text
  float boxOpacity = 0.55f;
};

struct ViewerDriver {
  virtual ~ViewerDriver() = default;
  // After the settings from the flags, before --print-settings.
  virtual void configure(ViewerSettings& settings) = 0;
  // Before the window opens: reads what it needs (InputError: exit 2, no window).
  virtual void open() = 0;
  // Once a frame, after the viewer applied the user's input.
  virtual void frame(DriverFrame& f, const DriverInput& in, double now) = 0;
  // The text to draw over this frame, for a framebuffer of `width` x `height`.
  virtual std::vector<OverlayText> overlay(const DriverFrame& f, int width, int height) = 0;
};

}  // namespace diffenv
