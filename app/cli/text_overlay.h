// text_overlay.h — text drawn on the CPU into a rendered image (figure labels, demo captions), deterministically.
//
// The glyphs are DejaVu Sans (Debian's fonts-dejavu-core, or fonts/DejaVuSans.ttf in a data folder),
// rasterised by Dear ImGui's stb_truetype at exactly the pixel size asked for (an ImFontAtlas per size,
// built without any ImGui context or window): the same pixels on every run and every Debian 12 machine.
// The image stays linear: text is blended in display space (what the tone-mapped PNG shows) and the result
// mapped back through the inverse of the display transform, so the PNG written from it shows exactly the
// blended 8-bit colours.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/core/settings.h"
#include "renderer/io/image_io.h"

namespace diffenv {

// The smallest size text is drawn at, in pixels.
inline constexpr int kMinTextPixels = 8;

// The TrueType font text is drawn with: the first data folder's fonts/DejaVuSans.ttf, else Debian's.
// Throws std::runtime_error naming both places when neither exists.
std::string textFontPath();

enum class TextAlign { Left, Center, Right };

struct TextStyle {
  int pixelSize = 14;                   // line height in pixels (the font's ascent to descent), >= kMinTextPixels
  float color[3] = {1.0f, 1.0f, 1.0f};  // display sRGB in [0, 1]
  float outline = 0.85f;                // opacity of a dark outline, pixelSize / 13 pixels wide (0: none)
  float box = 0.0f;                     // opacity of a dark box behind the text (0: none)
  int boxPadding = 6;                   // pixels around the text inside the box
};

// Width and height in pixels of `text` (UTF-8, one line) at `pixelSize`.
int textWidth(const std::string& text, int pixelSize);
inline int textHeight(int pixelSize) { return pixelSize < kMinTextPixels ? kMinTextPixels : pixelSize; }

// An 8-bit coverage mask of one line of text: width x height, row 0 at the top.
struct TextMask {
  int width = 0, height = 0;
  std::vector<uint8_t> alpha;
};
TextMask rasterizeText(const std::string& text, int pixelSize);

// Draws one line of text with its top edge at `y`; `x` is its left edge, centre or right edge by `align`.
// Pixels outside the image are clipped. Alpha becomes 1 where text, outline or box cover the pixel.
void drawText(ImageRGBA& image, const DisplaySettings& display, const std::string& text, int x, int y, TextAlign align,
              const TextStyle& style);

// The linear value whose display value (exposure, tone curve, sRGB) quantises to the 8-bit level `level`,
// per channel as displayColor computes it.
float linearForDisplayLevel(int level, const DisplaySettings& display);

}  // namespace diffenv
