// image.h — the linear RGBA float image every layer passes around: renders, references, environment levels.
#pragma once
#include <vector>

namespace diffenv {

// Linear RGBA float image, row 0 at the top (for an environment level: v = 0, straight up, +Y).
struct ImageRGBA {
  int width = 0;
  int height = 0;
  std::vector<float> rgba;  // width * height * 4
};

}  // namespace diffenv
