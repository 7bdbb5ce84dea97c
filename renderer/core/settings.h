// settings.h — what the user chose for shading and display, shared by the GPU renderer and the CPU reference.
#pragma once
#include <cstdint>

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
  float luminanceClamp = 0.0f;  // per-sample luminance cap, 0 = off
  // Perturb normals with the materials' normal maps (where the scene has them).
  bool normalMaps = true;
  // DE_TINT_BASECOLOR: the reflection times the material's base colour (not the paper's model).
  uint32_t tint = DE_TINT_NONE;
};

struct DisplaySettings {
  float exposureEv = 0.0f;
  uint32_t tonemap = DE_TONEMAP_ACES;
};

}  // namespace diffenv
