// layout.h — the demo's captions on screen: where and how big, the same for headless frames and the viewer.
#pragma once
#include <string>

#include "app/demo/timeline.h"
#include "renderer/core/settings.h"
#include "renderer/io/image_io.h"

namespace diffenv {

// One line of caption text in a dark box: the text's top-left corner, its size in pixels and the box's
// padding around it, in pixels of the image or framebuffer.
struct CaptionLine {
  std::string text;
  int x = 0, y = 0;
  int pixelSize = 14;
  int padding = 0;
  int width = 0, height = 0;  // of the text
};

struct DemoLayout {
  CaptionLine title;  // bottom centre, large (empty text: none)
  CaptionLine stats;  // top right (the viewer's panel is on the left): roughness, estimator, samples, fps, environment
};

inline constexpr float kCaptionBoxOpacity = 0.55f;

// Title: height / 18 px (40 px at 720p, at least 12), made smaller until it fits the width; stats 2/3 of it.
DemoLayout demoLayout(int width, int height, const DemoCaption& c);

// Draws the layout into a linear image (blended in display space, app/cli/text_overlay.h).
void drawDemoCaptions(ImageRGBA& image, const DisplaySettings& display, const DemoCaption& c);

// `base` (background, luminance clamp, ...) with what the timeline sets: its fields from the table of settings
// (replaced, or added: the environment's turn adds to the viewer's), the roughness source and the checker.
ShadingSettings applyDemoShading(const ShadingSettings& base, const ShadingSettings& timeline);

}  // namespace diffenv
