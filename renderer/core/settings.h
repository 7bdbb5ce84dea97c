// settings.h — what the user chose for shading and display, and the names they go by (renderer and reference).
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "shading_params.h"

namespace diffenv {

enum class RoughnessMode : uint32_t {
  Material = DE_ROUGH_MATERIAL,  // glTF roughnessFactor x texture; the built-in sphere's material
  Uniform = DE_ROUGH_UNIFORM,
  Checker = DE_ROUGH_CHECKER,
};

struct ShadingSettings {
  RoughnessMode roughnessMode = RoughnessMode::Material;
  float uniformRoughness = 0.25f;
  float checkerA = 0.0f;
  float checkerB = 0.6f;
  float checkerScale = 8.0f;  // squares per UV unit
  uint32_t method = DE_METHOD_PAPER;
  uint32_t samples = 16;  // cone samples per pixel per frame
  uint32_t seed = 1;
  bool background = true;
  // The background blurred by the kernel at this roughness about the view ray (kernel.glsl shadeBackground);
  // 0: the sharp environment.
  float backgroundRoughness = 0.0f;
  float luminanceClamp = 0.0f;  // per-sample luminance cap, 0 = off
  float envRotationDeg = 0.0f;  // environment rotation about +Y in degrees (kernel.glsl envFromWorld)
  // Perturb normals with the materials' normal maps (where the scene has them).
  bool normalMaps = true;
  // DE_TINT_BASECOLOR: the reflection times the material's base colour (not the paper's model).
  uint32_t tint = DE_TINT_NONE;
  // DE_VIEW_*: the shading, or a debug view of what the kernel is handed (roughness, cone, normal, UV).
  uint32_t view = DE_VIEW_SHADED;

  bool operator==(const ShadingSettings&) const = default;  // every member: a change restarts accumulation
};

struct DisplaySettings {
  float exposureEv = 0.0f;
  uint32_t tonemap = DE_TONEMAP_ACES;

  bool operator==(const DisplaySettings&) const = default;
};

// The names the command line, the settings file, the panel, the demo and the bench use, in the order
// of the DE_* constants (so a name's index is its value).
inline constexpr std::array<const char*, DE_METHOD_COUNT> kMethodNames = {"paper", "stratified", "filtered",
                                                                          "prefiltered"};
inline constexpr std::array<const char*, DE_TONEMAP_COUNT> kTonemapNames = {"aces", "reinhard", "clamp", "neutral",
                                                                            "agx"};
inline constexpr std::array<const char*, 3> kRoughnessSourceNames = {"material", "uniform", "checker"};
inline constexpr std::array<const char*, 2> kTintNames = {"none", "basecolor"};  // DE_TINT_*
inline constexpr std::array<const char*, DE_VIEW_COUNT> kViewNames = {"shaded", "roughness", "cone", "normal",
                                                                      "uv"};  // DE_VIEW_*

// "paper, stratified, filtered, prefiltered": for messages.
template <size_t N>
std::string joinNames(const std::array<const char*, N>& names) {
  std::string out;
  for (const char* n : names) out += (out.empty() ? "" : ", ") + std::string(n);
  return out;
}

// How a debug view (DE_VIEW_* other than shaded) is displayed: no exposure, the clamp curve, sRGB, so a PNG
// pixel is round(255 x its value) (kernel.glsl debugViewColor); a shaded view keeps `display`.
DisplaySettings displayForView(const DisplaySettings& display, uint32_t view);

// (cos rho, sin rho) of a rotation of `degrees` (FrameParams.envRotation.xy), exact at multiples of 90
// degrees (cos 90 is 0, not 6e-17), for any finite angle; (1, 0) for a non-finite one.
glm::dvec2 envRotationCosSin(double degrees);
// The same angle in (-180, 180] (what the panel and the settings file show).
double wrapDegrees(double degrees);

// kMethodNames[method]; "paper" for a value out of range.
const char* methodName(uint32_t method);
const char* tonemapName(uint32_t tonemap);  // "aces" for a value out of range
const char* roughnessSourceName(RoughnessMode mode);
const char* tintName(uint32_t tint);  // "none" for a value out of range
// The value a name stands for, ignoring case; nullopt for an unknown name. "none" is clamp too.
std::optional<uint32_t> methodFromName(const std::string& name);
std::optional<uint32_t> tonemapFromName(const std::string& name);
std::optional<RoughnessMode> roughnessSourceFromName(const std::string& name);
std::optional<uint32_t> tintFromName(const std::string& name);

}  // namespace diffenv
