// screenshot.h — the viewer's screenshots: the HDR target as a tone-mapped PNG or a linear EXR, never overwriting.
#pragma once
#include <ctime>
#include <string>

#include "renderer/core/result.h"
#include "renderer/gpu/renderer.h"

namespace diffenv {

// Creates (O_EXCL) and returns dir/diffenv-YYYYMMDD-HHMMSS-N.ext with the first N that no file has,
// so no earlier screenshot is ever replaced, even by another viewer at the same second.
Result<std::string> reserveScreenshotPath(const std::string& dir, const std::string& ext, std::time_t now);

// Reads the target back and writes it: .png through displayColor with `display` (exactly what
// `diffenv render -o x.png` writes), .exr linear half float. No frame may be in flight.
// `path` empty: a reserved name in the current directory with extension `ext` ("png" or "exr").
Result<std::string> writeScreenshot(Renderer& r, const std::string& path, const std::string& ext,
                                    const DisplaySettings& display);

}  // namespace diffenv
