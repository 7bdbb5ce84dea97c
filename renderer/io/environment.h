// environment.h — the HDR lat-long environment on the CPU: loading, sanitising, mips, bilinear lookup.
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/core/image.h"
#include "renderer/core/result.h"

namespace diffenv {

// One level of the environment: an RGBA float image, row 0 = v = 0 = straight up (+Y).
using EnvLevel = ImageRGBA;

// What sanitising found and changed in the source texels.
struct SanitizeReport {
  long nanTexels = 0;       // set to 0
  long infTexels = 0;       // +Inf set to kMaxRadiance; -Inf set to 0
  long negativeTexels = 0;  // negative components set to 0
  long clampedTexels = 0;   // components above kMaxRadiance set to kMaxRadiance
  float maxValue = 0.0f;    // largest component after sanitising
};

struct Environment {
  std::string name;              // the file name, or "builtin"
  std::vector<EnvLevel> levels;  // level 0 full size, then 2x2 box-filtered down to 1x1
  SanitizeReport report;
};

struct EnvLimits {
  int maxDimension = 16384;          // per side; the renderer also applies maxImageDimension2D
  long long maxPixels = 64ll << 20;  // width * height
  long long maxFileBytes = 1ll << 30;
};

// Largest radiance kept: fits half floats (65504) with margin, above the brightest real suns.
inline constexpr float kMaxRadiance = 65000.0f;

// Loads a Radiance .hdr or OpenEXR lat-long map (any format OIIO reads). Checks the header (size,
// channels) before reading pixels; sanitises NaN/Inf/negative texels; builds the mip chain.
// Errors name the file and the cause on one line.
Result<Environment> loadEnvironment(const std::string& path, const EnvLimits& limits = {});

// The built-in environment, generated in code: sky gradient, sun disc, horizon, checkered floor and
// a few bright panels, so blur at every scale is visible. width x width/2 texels.
Environment makeBuiltinEnvironment(int width = 1024);

// Finds an environment by short name among installed HDRIs (Blender's studio lights from Debian's
// blender-data, e.g. "courtyard"); empty if not installed.
std::string findInstalledEnvironment(const std::string& shortName);
std::vector<std::string> listInstalledEnvironments();

// Replaces NaN, Inf and negative texels; overwrites `report` with what it found. Level 0 only.
void sanitizeLevel(EnvLevel& level, SanitizeReport& report);

// (Re)builds levels 1.. from level 0 with a 2x2 box filter (odd sizes: the last row/column is
// averaged into the previous texel, so each level is floor(size / 2), at least 1).
void buildMips(Environment& env);

// Bilinear lookup at one level, exactly as a Vulkan sampler with linear filtering, u REPEAT and
// v CLAMP_TO_EDGE, unnormalised coordinate x = u * width - 0.5.
glm::dvec3 sampleLevel(const EnvLevel& level, glm::dvec2 uv);

// Trilinear lookup at a fractional level (clamped to the chain), as textureLod does.
glm::dvec3 sampleEnvironment(const Environment& env, glm::dvec2 uv, double lod);

}  // namespace diffenv
