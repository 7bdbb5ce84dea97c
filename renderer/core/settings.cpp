// settings.cpp — the names of estimators, tone curves, roughness sources and tints, both ways; the
// environment rotation's angle; the display of debug views.
#include "renderer/core/settings.h"

#include <cmath>

#include "renderer/core/strings.h"

namespace diffenv {

namespace {

template <size_t N>
std::optional<uint32_t> indexOf(const std::array<const char*, N>& names, const std::string& name) {
  const std::string want = asciiLower(name);
  for (size_t i = 0; i < N; ++i)
    if (want == names[i]) return uint32_t(i);
  return std::nullopt;
}

}  // namespace

glm::dvec2 envRotationCosSin(double degrees) {
  if (!std::isfinite(degrees)) return glm::dvec2(1.0, 0.0);
  double d = std::fmod(degrees, 360.0);  // exact
  if (d < 0.0) d += 360.0;
  const double quarter = d / 90.0;
  if (quarter == std::floor(quarter)) {  // 0, 90, 180, 270: exact cosines and sines
    static const glm::dvec2 exact[4] = {{1.0, 0.0}, {0.0, 1.0}, {-1.0, 0.0}, {0.0, -1.0}};
    return exact[int(quarter) % 4];
  }
  const double r = glm::radians(d);
  return glm::dvec2(std::cos(r), std::sin(r));
}

DisplaySettings displayForView(const DisplaySettings& display, uint32_t view) {
  return view == DE_VIEW_SHADED ? display : DisplaySettings{0.0f, DE_TONEMAP_CLAMP};
}

double wrapDegrees(double degrees) {
  if (!std::isfinite(degrees)) return 0.0;
  double d = std::fmod(degrees, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

const char* methodName(uint32_t method) {
  return method < kMethodNames.size() ? kMethodNames[method] : kMethodNames[0];
}

const char* tonemapName(uint32_t tonemap) {
  return tonemap < kTonemapNames.size() ? kTonemapNames[tonemap] : kTonemapNames[0];
}

const char* roughnessSourceName(RoughnessMode mode) {
  const uint32_t m = uint32_t(mode);
  return m < kRoughnessSourceNames.size() ? kRoughnessSourceNames[m] : kRoughnessSourceNames[0];
}

const char* tintName(uint32_t tint) { return tint < kTintNames.size() ? kTintNames[tint] : kTintNames[0]; }

std::optional<uint32_t> methodFromName(const std::string& name) { return indexOf(kMethodNames, name); }

std::optional<uint32_t> tintFromName(const std::string& name) { return indexOf(kTintNames, name); }

std::optional<uint32_t> tonemapFromName(const std::string& name) {
  if (asciiLower(name) == "none") return DE_TONEMAP_CLAMP;
  return indexOf(kTonemapNames, name);
}

std::optional<RoughnessMode> roughnessSourceFromName(const std::string& name) {
  if (std::optional<uint32_t> i = indexOf(kRoughnessSourceNames, name)) return RoughnessMode(*i);
  return std::nullopt;
}

}  // namespace diffenv
