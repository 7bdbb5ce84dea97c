// refs.h — the bench's reference cache: one CPU ground truth per scene x environment, reused while its key matches.
#pragma once
#include <string>

#include "app/bench/bench.h"
#include "renderer/core/settings.h"
#include "renderer/cpu/raster.h"
#include "renderer/io/environment.h"
#include "renderer/io/image_io.h"

namespace diffenv {

// Everything the reference depends on, as text: scene geometry signature, environment, roughness source,
// camera, size, quadrature density, the rasteriser's sub-pixel bits (its coverage) and the program's version.
std::string referenceKey(const BenchScene& s, const std::string& envKey, const ShadingSettings& shading, int w, int h,
                         double density, const std::string& version, int subPixelBits = kLavapipeSubPixelBits);

// DIR/refs/<scene>-<env>-<W>x<H>.exr (float) and .key: read when the key file matches, else computed on the
// CPU (all cores) and written atomically. `reused` tells which. Throws std::runtime_error on write failures.
ImageRGBA cachedReference(const BenchScene& s, const Environment& env, const std::string& envName,
                          const std::string& envKey, const ShadingSettings& shading, int w, int h, double density,
                          const std::string& refsDir, const std::string& version, bool* reused = nullptr,
                          int subPixelBits = kLavapipeSubPixelBits);

}  // namespace diffenv
