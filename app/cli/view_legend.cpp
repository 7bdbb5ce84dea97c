// view_legend.cpp — the cone view's colour bar drawn into a rendered image, with kernel.glsl's own colour map.
#include "app/cli/view_legend.h"

#include <algorithm>

#include "app/cli/text_overlay.h"
#include "renderer/core/settings.h"
#include "renderer/core/shading.h"
#include "shading_params.h"

namespace diffenv {

namespace {

constexpr int kPad = 4, kBar = 8, kText = 13;

}  // namespace

int viewLegendHeight(int height) {
  const int strip = kPad + kBar + kPad + textHeight(kText) + kPad;
  return height >= 4 * strip ? strip : 0;  // on a smaller image it would hide what it explains
}

void drawViewLegend(ImageRGBA& image, uint32_t view) {
  const int strip = viewLegendHeight(image.height);
  if (view != DE_VIEW_CONE || strip == 0 || image.width < 160) return;
  const DisplaySettings display = displayForView(DisplaySettings{}, view);
  const int top = image.height - strip, x0 = kPad, x1 = image.width - kPad;
  auto set = [&](int x, int y, glm::dvec3 c) {
    float* p = &image.rgba[(size_t(y) * image.width + x) * 4];
    p[0] = float(c.x), p[1] = float(c.y), p[2] = float(c.z), p[3] = 1.0f;
  };
  for (int y = top; y < image.height; ++y)  // a black strip, so the labels read on any image
    for (int x = 0; x < image.width; ++x) set(x, y, glm::dvec3(0.0));
  for (int x = x0; x < x1; ++x) {
    const double t = double(x - x0) / std::max(1, x1 - x0 - 1);  // half-angle t pi/2: 0 .. 90 degrees
    const glm::dvec3 c = shading::debugViewColor(DE_VIEW_CONE, t, glm::dvec3(0.0), glm::dvec2(0.0));
    for (int y = top + kPad; y < top + kPad + kBar; ++y) set(x, y, c);
  }
  TextStyle style;
  style.pixelSize = kText;
  style.outline = 0.0f;
  const int y = top + kPad + kBar + kPad;
  drawText(image, display, "0\xc2\xb0", x0, y, TextAlign::Left, style);
  drawText(image, display, "cone half-angle t \xc2\xb7 90\xc2\xb0", (x0 + x1) / 2, y, TextAlign::Center, style);
  drawText(image, display, "90\xc2\xb0", x1, y, TextAlign::Right, style);
}

}  // namespace diffenv
