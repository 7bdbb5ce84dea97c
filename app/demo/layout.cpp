// layout.cpp — caption placement and the CPU drawing of it.
#include "app/demo/layout.h"

#include <algorithm>
#include <cmath>

#include "app/cli/settings_table.h"
#include "app/cli/text_overlay.h"

namespace diffenv {

namespace {

constexpr int kSmallest = 12;  // captions never get smaller than this; longer text is cut short instead

int paddingFor(int px) { return std::max(3, px / 4); }

CaptionLine fit(const std::string& text, int pixelSize, int maxWidth) {
  CaptionLine l;
  l.text = text;
  l.pixelSize = std::max(kSmallest, pixelSize);
  // Shrink by about 6% a step (the width is close to linear in the size) until it fits with its box.
  while (l.pixelSize > kSmallest && textWidth(text, l.pixelSize) + 2 * paddingFor(l.pixelSize) > maxWidth)
    l.pixelSize = std::max(kSmallest, l.pixelSize - std::max(1, l.pixelSize / 16));
  // Still too wide at the smallest size: cut it short with an ellipsis (whole UTF-8 characters).
  if (textWidth(l.text, l.pixelSize) + 2 * paddingFor(l.pixelSize) > maxWidth) {
    std::string t = text;
    while (!t.empty() && textWidth(t + "...", l.pixelSize) + 2 * paddingFor(l.pixelSize) > maxWidth) {
      t.pop_back();
      while (!t.empty() && (static_cast<unsigned char>(t.back()) & 0xC0) == 0x80) t.pop_back();
      if (!t.empty() && static_cast<unsigned char>(t.back()) >= 0xC0) t.pop_back();
    }
    l.text = t + "...";
  }
  l.padding = paddingFor(l.pixelSize);
  l.width = textWidth(l.text, l.pixelSize);
  l.height = textHeight(l.pixelSize);
  return l;
}

}  // namespace

DemoLayout demoLayout(int width, int height, const DemoCaption& c) {
  DemoLayout d;
  const int margin = std::max(4, height / 40);
  const int big = std::max(kSmallest, int(std::lround(height / 18.0)));
  d.title = fit(c.title, big, width - 2 * margin);
  d.title.x = (width - d.title.width) / 2;
  d.title.y = height - margin - d.title.padding - d.title.height;
  d.stats = fit(c.stats, (2 * big + 1) / 3, width - 2 * margin);
  d.stats.x =
      std::max(margin + d.stats.padding, width - margin - d.stats.padding - d.stats.width);  // clear of the panel
  d.stats.y = margin + d.stats.padding;
  return d;
}

void drawDemoCaptions(ImageRGBA& image, const DisplaySettings& display, const DemoCaption& c) {
  const DemoLayout d = demoLayout(image.width, image.height, c);
  for (const CaptionLine* l : {&d.stats, &d.title}) {
    if (l->text.empty()) continue;
    TextStyle style;
    style.pixelSize = l->pixelSize;
    style.outline = 0.0f;
    style.box = kCaptionBoxOpacity;
    style.boxPadding = l->padding;
    drawText(image, display, l->text, l->x, l->y, TextAlign::Left, style);
  }
}

ShadingSettings applyDemoShading(const ShadingSettings& base, const ShadingSettings& timeline) {
  ViewerSettings b, t;
  b.shading = base;
  t.shading = timeline;
  applyTimelineFields(t, b);  // the table's timeline fields: replaced, or added (app/cli/settings_table.cpp)
  b.shading.roughnessMode = timeline.roughnessMode;  // and what the checker's fade made of them
  b.shading.checkerA = timeline.checkerA;
  b.shading.checkerB = timeline.checkerB;
  return b.shading;
}

}  // namespace diffenv
