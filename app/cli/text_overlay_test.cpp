// text_overlay_test.cpp — the CPU text: glyph metrics, determinism, display-space blending, the inverse display curve.
#include "app/cli/text_overlay.h"

#include <gtest/gtest.h>

#include "renderer/io/image_io.h"
#include "shading_params.h"

namespace diffenv {
namespace {

ImageRGBA grey(int w, int h, float v) {
  ImageRGBA img;
  img.width = w;
  img.height = h;
  img.rgba.assign(size_t(w) * h * 4, v);
  for (size_t i = 3; i < img.rgba.size(); i += 4) img.rgba[i] = 1.0f;
  return img;
}

TEST(TextOverlay, InverseDisplayHitsEveryLevel) {
  for (uint32_t op : {uint32_t(DE_TONEMAP_ACES), uint32_t(DE_TONEMAP_REINHARD), uint32_t(DE_TONEMAP_CLAMP)})
    for (float ev : {-3.0f, 0.0f, 2.5f}) {
      DisplaySettings d;
      d.tonemap = op;
      d.exposureEv = ev;
      ImageRGBA img = grey(256, 1, 0.0f);
      for (int l = 0; l < 256; ++l)
        for (int c = 0; c < 3; ++c) img.rgba[size_t(l) * 4 + c] = linearForDisplayLevel(l, d);
      std::vector<unsigned char> out = toDisplay8(img, d);
      for (int l = 0; l < 256; ++l) ASSERT_EQ(int(out[size_t(l) * 4]), l) << "tonemap " << op << " ev " << ev;
    }
}

TEST(TextOverlay, MetricsFollowTheScale) {
  EXPECT_EQ(textHeight(1), 13);
  EXPECT_EQ(textHeight(3), 39);
  const int w1 = textWidth("t = 0.4", 1);
  EXPECT_GT(w1, 0);
  EXPECT_EQ(textWidth("t = 0.4", 3), 3 * w1);
  EXPECT_EQ(textWidth("", 2), 0);
  TextMask m = rasterizeText("Ag", 2);
  EXPECT_EQ(m.width, textWidth("Ag", 2));
  EXPECT_EQ(m.height, 26);
  int lit = 0;
  for (uint8_t a : m.alpha) lit += a > 0;
  EXPECT_GT(lit, 20);
  // Malformed UTF-8 draws the fallback glyph rather than failing.
  EXPECT_GT(textWidth(std::string("a\xff\xc3"), 1), 0);
}

TEST(TextOverlay, SameTextSamePixels) {
  ImageRGBA a = grey(120, 40, 0.2f), b = a;
  TextStyle st;
  st.scale = 2;
  st.box = 0.5f;
  drawText(a, {}, "Mirror, t = 0", 60, 8, TextAlign::Center, st);
  drawText(b, {}, "Mirror, t = 0", 60, 8, TextAlign::Center, st);
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST(TextOverlay, WhiteTextOnlyInsideItsBox) {
  ImageRGBA img = grey(100, 30, 0.05f);
  const ImageRGBA before = img;
  TextStyle st;
  st.outline = 0.0f;
  drawText(img, {}, "HI", 10, 5, TextAlign::Left, st);
  std::vector<unsigned char> d = toDisplay8(img, {});
  const int w = textWidth("HI", 1);
  int white = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      size_t i = (size_t(y) * img.width + x) * 4;
      bool inside = x >= 10 && x < 10 + w && y >= 5 && y < 5 + 13;
      if (!inside) { ASSERT_EQ(img.rgba[i], before.rgba[i]) << x << "," << y; }
      white += d[i] == 255 && d[i + 1] == 255 && d[i + 2] == 255;
    }
  EXPECT_GT(white, 10);
}

// Text running off the image is cut, not wrapped or shifted: the small image holds exactly the pixels of
// the same draw on a canvas large enough for all of it, at the matching place.
TEST(TextOverlay, ClipsAtTheEdges) {
  TextStyle st;
  st.scale = 4;
  st.box = 0.6f;
  const int w = 16, h = 8;
  const int ox = 400, oy = 120, bigW = 900, bigH = 300;  // where the small image lies in the big one
  struct Case {
    int x, y;
    TextAlign align;
  } cases[] = {{-20, -10, TextAlign::Left}, {15, 7, TextAlign::Right}, {8, -30, TextAlign::Center}};
  for (const Case& c : cases) {
    ImageRGBA small = grey(w, h, 0.3f), big = grey(bigW, bigH, 0.3f);
    const ImageRGBA before = small;
    drawText(small, {}, "clipped text", c.x, c.y, c.align, st);
    drawText(big, {}, "clipped text", c.x + ox, c.y + oy, c.align, st);
    ASSERT_EQ(small.rgba.size(), size_t(w) * h * 4);  // nothing written past the image
    int drawn = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int k = 0; k < 4; ++k) {
          const size_t i = (size_t(y) * w + x) * 4 + k;
          ASSERT_EQ(small.rgba[i], big.rgba[(size_t(y + oy) * bigW + (x + ox)) * 4 + k])
              << "case " << c.x << "," << c.y << " pixel " << x << "," << y;
          drawn += small.rgba[i] != before.rgba[i];
        }
    EXPECT_GT(drawn, 0) << "case " << c.x << "," << c.y << ": the visible part was not drawn";
  }
}

}  // namespace
}  // namespace diffenv
