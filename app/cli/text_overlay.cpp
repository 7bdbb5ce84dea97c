// text_overlay.cpp — DejaVu Sans rasterised on the CPU at the asked pixel size, blended in display space.
#include "app/cli/text_overlay.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include <imgui.h>

#include "renderer/core/shading.h"
#include "renderer/io/data_dirs.h"

namespace diffenv {

namespace {

// DejaVu Sans at one pixel size, rasterised once (1x oversampling, glyphs snapped to whole pixels so
// every run gives the same coverage). No ImGui context needed.
struct SizedFont {
  ImFontAtlas atlas;
  ImFont* font = nullptr;
  unsigned char* pixels = nullptr;
  int width = 0, height = 0;
  explicit SizedFont(int pixelSize) {
    ImFontConfig cfg;
    cfg.OversampleH = cfg.OversampleV = 1;
    cfg.PixelSnapH = true;
    static const ImWchar ranges[] = {0x0020, 0x00FF, 0x0370, 0x03FF, 0x2010, 0x205E, 0x2190, 0x22FF, 0xFFFD, 0xFFFD, 0};
    font = atlas.AddFontFromFileTTF(textFontPath().c_str(), float(pixelSize), &cfg, ranges);
    if (!font || !atlas.Build()) throw std::runtime_error("cannot rasterise the font " + textFontPath());
    atlas.GetTexDataAsAlpha8(&pixels, &width, &height);
  }
};

const SizedFont& fontAt(int pixelSize) {
  static std::mutex mutex;
  static std::map<int, std::unique_ptr<SizedFont>> fonts;
  std::lock_guard<std::mutex> lock(mutex);
  std::unique_ptr<SizedFont>& f = fonts[textHeight(pixelSize)];
  if (!f) f = std::make_unique<SizedFont>(textHeight(pixelSize));
  return *f;
}

// Decodes UTF-8; malformed bytes come out as U+FFFD (drawn as the font's fallback glyph).
std::vector<unsigned> codepoints(const std::string& s) {
  std::vector<unsigned> out;
  for (size_t i = 0; i < s.size();) {
    unsigned char c = (unsigned char)s[i];
    int extra = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (extra < 0 || i + size_t(extra) >= s.size()) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    unsigned cp = extra == 0 ? c : c & (0x3F >> extra);
    bool ok = true;
    for (int k = 1; k <= extra; ++k) {
      unsigned char n = (unsigned char)s[i + k];
      if ((n >> 6) != 2) ok = false;
      cp = (cp << 6) | (n & 0x3F);
    }
    out.push_back(ok ? cp : 0xFFFD);
    i += ok ? size_t(extra) + 1 : 1;
  }
  return out;
}

const ImFontGlyph* glyphFor(const SizedFont& f, unsigned cp) {
  if (cp > 0xFFFF) cp = 0xFFFD;
  return f.font->FindGlyph(ImWchar(cp));  // the fallback glyph for code points the font lacks
}

double displayOf(double linear, double scale, uint32_t op) {
  return shading::displayColor(shading::vec3(linear), scale, op).x;
}

unsigned char quantizeLevel(double c) {
  if (!(c > 0.0)) return 0;
  if (c >= 1.0) return 255;
  return (unsigned char)std::lround(c * 255.0);
}

}  // namespace

std::string textFontPath() {
  static const std::string path = [] {
    std::string p = findData("fonts/DejaVuSans.ttf");
    if (!p.empty()) return p;
    std::error_code ec;
    const char* debian = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";  // fonts-dejavu-core
    return std::filesystem::is_regular_file(debian, ec) ? std::string(debian) : std::string();
  }();
  if (path.empty())
    throw std::runtime_error(
        "no font for text in images: fonts/DejaVuSans.ttf is in no data folder and "
        "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf is missing (Debian: apt install fonts-dejavu-core)");
  return path;
}

int textWidth(const std::string& text, int pixelSize) {
  const SizedFont& f = fontAt(pixelSize);
  double w = 0.0;  // advances are fractional; the pen rounds once per glyph as rasterizeText does
  int pen = 0;
  for (unsigned cp : codepoints(text))
    if (const ImFontGlyph* g = glyphFor(f, cp)) w += g->AdvanceX, pen = int(std::lround(w));
  return pen;
}

TextMask rasterizeText(const std::string& text, int pixelSize) {
  const SizedFont& f = fontAt(pixelSize);
  TextMask m;
  m.width = textWidth(text, pixelSize);
  m.height = textHeight(pixelSize);
  m.alpha.assign(size_t(m.width) * m.height, 0);
  double pen = 0.0;
  for (unsigned cp : codepoints(text)) {
    const ImFontGlyph* g = glyphFor(f, cp);
    if (!g) continue;
    if (g->Visible) {
      const int u0 = int(std::lround(g->U0 * f.width)), v0 = int(std::lround(g->V0 * f.height));
      const int gw = int(std::lround(g->U1 * f.width)) - u0, gh = int(std::lround(g->V1 * f.height)) - v0;
      const int ox = int(std::lround(pen + g->X0)), oy = int(std::lround(g->Y0));
      for (int gy = 0; gy < gh; ++gy)
        for (int gx = 0; gx < gw; ++gx) {
          const uint8_t a = f.pixels[size_t(v0 + gy) * f.width + (u0 + gx)];
          const int x = ox + gx, y = oy + gy;
          if (a && x >= 0 && y >= 0 && x < m.width && y < m.height) {
            uint8_t& d = m.alpha[size_t(y) * m.width + x];
            d = std::max(d, a);
          }
        }
    }
    pen += g->AdvanceX;
  }
  return m;
}

float linearForDisplayLevel(int level, const DisplaySettings& display) {
  level = std::clamp(level, 0, 255);
  if (level == 0) return 0.0f;
  const double scale = std::exp2(double(display.exposureEv));
  // The display curve is continuous and non-decreasing: bisect (in log space) for the level's centre;
  // the top level aims just inside it, since Reinhard only reaches 1 at infinity.
  const double target = level == 255 ? 254.75 / 255.0 : level / 255.0;
  double lo = std::log(1e-12 / scale), hi = std::log(1e6 / scale);
  for (int i = 0; i < 100; ++i) {
    double mid = 0.5 * (lo + hi);
    (displayOf(std::exp(mid), scale, display.tonemap) < target ? lo : hi) = mid;
  }
  // Of the two ends, the float that lands on the level (they differ only in the last bits).
  for (double e : {hi, lo}) {
    float v = float(std::exp(e));
    if (quantizeLevel(displayOf(v, scale, display.tonemap)) == level) return v;
  }
  return float(std::exp(hi));
}

namespace {

// Coverage of the text and of its outline on the padded rectangle at (x0, y0) of the image.
struct TextCoverage {
  int x0 = 0, y0 = 0, width = 0, height = 0;
  std::vector<float> text, ring;
};

// Separable square dilation of `a` (w x h) by `radius`, times `scale`.
std::vector<float> dilate(const std::vector<float>& a, int w, int h, int radius, float scale) {
  std::vector<float> rows(size_t(w) * h, 0.0f), out(size_t(w) * h, 0.0f);
  for (int py = 0; py < h; ++py)
    for (int px = 0; px < w; ++px) {
      float m = 0.0f;
      for (int d = -radius; d <= radius; ++d)
        if (px + d >= 0 && px + d < w) m = std::max(m, a[size_t(py) * w + px + d]);
      rows[size_t(py) * w + px] = m;
    }
  for (int py = 0; py < h; ++py)
    for (int px = 0; px < w; ++px) {
      float m = 0.0f;
      for (int d = -radius; d <= radius; ++d)
        if (py + d >= 0 && py + d < h) m = std::max(m, rows[size_t(py + d) * w + px]);
      out[size_t(py) * w + px] = m * scale;
    }
  return out;
}

TextCoverage textCoverage(const std::string& text, int x, int y, TextAlign align, const TextStyle& style) {
  const int px = textHeight(style.pixelSize);
  const TextMask mask = rasterizeText(text, px);
  if (align == TextAlign::Center) x -= mask.width / 2;
  else if (align == TextAlign::Right) x -= mask.width;
  const int ring = style.outline > 0.0f ? std::max(1, int(std::lround(px / 13.0))) : 0;  // ~1/13 em
  const int pad = std::max(ring, style.box > 0.0f ? std::max(style.boxPadding, 0) : 0);
  TextCoverage c;
  c.width = mask.width + 2 * pad;
  c.height = mask.height + 2 * pad;
  c.x0 = x - pad;
  c.y0 = y - pad;
  c.text.assign(size_t(c.width) * c.height, 0.0f);
  for (int my = 0; my < mask.height; ++my)
    for (int mx = 0; mx < mask.width; ++mx)
      c.text[size_t(my + pad) * c.width + (mx + pad)] = mask.alpha[size_t(my) * mask.width + mx] / 255.0f;
  c.ring = ring > 0 ? dilate(c.text, c.width, c.height, ring, style.outline)  // the outline: the text dilated
                    : std::vector<float>(c.text.size(), 0.0f);
  return c;
}

// Box, outline and text over each covered pixel in display space, mapped back to linear through the
// inverse of the display transform (so the PNG shows exactly the blended 8-bit colours).
void blendCoverage(ImageRGBA& image, const DisplaySettings& display, const TextCoverage& c, const TextStyle& style) {
  std::array<float, 256> toLinear;
  for (int l = 0; l < 256; ++l) toLinear[l] = linearForDisplayLevel(l, display);
  const double scaleEv = std::exp2(double(display.exposureEv));
  const float ba = std::max(style.box, 0.0f);
  for (int py = std::max(0, -c.y0); py < std::min(c.height, image.height - c.y0); ++py)
    for (int px = std::max(0, -c.x0); px < std::min(c.width, image.width - c.x0); ++px) {
      const float ta = c.text[size_t(py) * c.width + px], ra = c.ring[size_t(py) * c.width + px];
      if (ta <= 0.0f && ra <= 0.0f && ba <= 0.0f) continue;
      float* p = &image.rgba[(size_t(c.y0 + py) * image.width + (c.x0 + px)) * 4];
      shading::vec3 d = shading::displayColor(shading::vec3(p[0], p[1], p[2]), scaleEv, display.tonemap);
      for (int k = 0; k < 3; ++k) {
        double v = d[k] * (1.0 - ba);
        v *= 1.0 - ra;
        v = v * (1.0 - ta) + double(style.color[k]) * ta;
        p[k] = toLinear[quantizeLevel(v)];
      }
      const float cover = 1.0f - (1.0f - ba) * (1.0f - ra) * (1.0f - ta);
      p[3] = p[3] + (1.0f - p[3]) * cover;
    }
}

}  // namespace

void drawText(ImageRGBA& image, const DisplaySettings& display, const std::string& text, int x, int y, TextAlign align,
              const TextStyle& style) {
  if (image.width <= 0 || image.height <= 0 || text.empty()) return;
  blendCoverage(image, display, textCoverage(text, x, y, align, style), style);
}

}  // namespace diffenv
