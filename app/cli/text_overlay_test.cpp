// text_overlay_test.cpp — the CPU text: a real TrueType font at its pixel size, determinism, display-space
// blending, clipping, the inverse display curve.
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

TEST(TextOverlay, TrueTypeAtItsPixelSize) {
  EXPECT_NE(textFontPath().find("DejaVuSans.ttf"), std::string::npos);
  EXPECT_EQ(textHeight(13), 13);
  EXPECT_EQ(textHeight(40), 40);
  EXPECT_EQ(textHeight(2), kMinTextPixels);
  // A proportional font: "W" is wider than "i", and the width grows with the size (close to linearly,
  // not by whole factors: 17 px is not 13 px enlarged).
  EXPECT_GT(textWidth("WWWW", 20), 2 * textWidth("iiii", 20));
  const int w13 = textWidth("Diffused environment", 13), w17 = textWidth("Diffused environment", 17),
            w40 = textWidth("Diffused environment", 40);
  EXPECT_GT(w17, w13);
  EXPECT_NEAR(double(w40) / w13, 40.0 / 13.0, 0.25);
  EXPECT_EQ(textWidth("", 20), 0);
  TextMask m = rasterizeText("Ag", 40);
  EXPECT_EQ(m.width, textWidth("Ag", 40));
  EXPECT_EQ(m.height, 40);
  // Antialiased coverage (a rasterised outline, not a scaled bitmap font): many partial values.
  int partial = 0, full = 0;
  for (uint8_t a : m.alpha) partial += a > 0 && a < 255, full += a == 255;
  EXPECT_GT(partial, 40);
  EXPECT_GT(full, 100);
  // The descender of "g" reaches below the baseline row of "A"'s foot: ink in the bottom fifth.
  int low = 0;
  for (int y = m.height * 4 / 5; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x) low += m.alpha[size_t(y) * m.width + x] > 128;
  EXPECT_GT(low, 5);
  // Malformed UTF-8 draws the replacement glyph rather than failing.
  EXPECT_GT(textWidth(std::string("a\xff\xc3"), 13), textWidth("a", 13));
}

TEST(TextOverlay, SameTextSamePixels) {
  ImageRGBA a = grey(120, 40, 0.2f), b = a;
  TextStyle st;
  st.pixelSize = 26;
  st.box = 0.5f;
  drawText(a, {}, "Mirror, t = 0", 60, 8, TextAlign::Center, st);
  drawText(b, {}, "Mirror, t = 0", 60, 8, TextAlign::Center, st);
  EXPECT_EQ(a.rgba, b.rgba);
}

TEST(TextOverlay, WhiteTextOnlyInsideItsBox) {
  ImageRGBA img = grey(100, 40, 0.05f);
  const ImageRGBA before = img;
  TextStyle st;
  st.pixelSize = 26;  // stems over two pixels wide: some fully covered (white) pixels
  st.outline = 0.0f;
  drawText(img, {}, "HI", 10, 5, TextAlign::Left, st);
  std::vector<unsigned char> d = toDisplay8(img, {});
  const int w = textWidth("HI", st.pixelSize);
  int white = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      size_t i = (size_t(y) * img.width + x) * 4;
      bool inside = x >= 10 && x < 10 + w && y >= 5 && y < 5 + textHeight(st.pixelSize);
      if (!inside) { ASSERT_EQ(img.rgba[i], before.rgba[i]) << x << "," << y; }
      white += d[i] == 255 && d[i + 1] == 255 && d[i + 2] == 255;
    }
  EXPECT_GT(white, 10);
}

// Text running off the image is cut, not wrapped or shifted: the small image holds exactly the pixels of
// the same draw on a canvas large enough for all of it, at the matching place.
TEST(TextOverlay, ClipsAtTheEdges) {
  TextStyle st;
  st.pixelSize = 52;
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
