// shading_params.h — parameter blocks and constants shared by GLSL and C++ (one definition, no hand-written offsets).
//
// Every member is 16 bytes (vec4, uvec4) or 64 bytes (mat4), so the std140/std430 layout in GLSL is the
// plain C++ layout; DE_CHECK_MEMBER asserts that for each member, and renderer/gpu/params_test.cpp
// compares the offsets glslang reflects from the real shaders with offsetof().
#ifndef DE_SHADING_PARAMS_H
#define DE_SHADING_PARAMS_H

#ifdef __cplusplus
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
namespace diffenv::gpu {
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
using mat4 = glm::mat4;
#endif

// Estimators of the paper's kernel (--method).
#define DE_METHOD_PAPER 0u        // independent uniform (theta, phi), full-resolution lookups
#define DE_METHOD_STRATIFIED 1u   // scrambled Sobol (0,2)-sequence in (theta, phi), full resolution
#define DE_METHOD_FILTERED 2u     // filtered importance sampling: per-sample mip from solid angle
#define DE_METHOD_PREFILTERED 3u  // lookup into the roughness pyramid prefiltered with the kernel
#define DE_METHOD_COUNT 4u
// Not a user's choice: the frames after a prefiltered one, the pyramid plus an unbiased estimate of its
// error (kernel.glsl: estimatePrefilteredCorrected), so the running mean converges to the exact value.
#define DE_METHOD_PREFILTERED_CORRECTED 4u
#define DE_SHADE_PIPELINES 5u  // shade.frag specialised for each of the methods above

// Where roughness t comes from (FrameParams.sampling.w).
#define DE_ROUGH_MATERIAL 0u  // glTF roughnessFactor x metallicRoughness texture (G channel)
#define DE_ROUGH_UNIFORM 1u   // FrameParams.roughness.w everywhere
#define DE_ROUGH_CHECKER 2u   // checker of roughness.x / roughness.y over UVs, roughness.z squares per unit

// FrameParams.flags.x bits.
#define DE_FLAG_BACKGROUND 1u  // draw the environment behind the model (else black, alpha 0)

// Tone curves of displayColor (kernel.glsl); the names are kTonemapNames (renderer/core/settings.h).
#define DE_TONEMAP_ACES 0u      // Narkowicz's ACES fit
#define DE_TONEMAP_REINHARD 1u  // x / (1 + x)
#define DE_TONEMAP_CLAMP 2u     // min(x, 1)
#define DE_TONEMAP_NEUTRAL 3u   // Khronos PBR Neutral
#define DE_TONEMAP_AGX 4u       // AgX (three.js's)
#define DE_TONEMAP_COUNT 5u

// What the reflection is multiplied by (--tint; ShadingSettings::tint).
#define DE_TINT_NONE 0u       // nothing: the paper's model, the reflection alone
#define DE_TINT_BASECOLOR 1u  // the material's base colour, baseColorFactor x baseColorTexture

// What shade.frag shows (--view; ShadingSettings::view): the shading, or what the kernel is handed at each pixel.
#define DE_VIEW_SHADED 0u     // the diffused environment lookup
#define DE_VIEW_ROUGHNESS 1u  // grey t (after the checker, the material texture and its transform)
#define DE_VIEW_CONE 2u       // the cone's half-angle t pi/2 as the turbo colour map, 0 .. 90 degrees
#define DE_VIEW_NORMAL 3u     // the shading normal after the normal map, 0.5 n + 0.5
#define DE_VIEW_UV 4u         // TEXCOORD_0 (or the spherical fallback), fract(u), fract(v), 0
#define DE_VIEW_COUNT 5u

// Descriptor bindings (set 0: per frame; set 1: per material).
#define DE_BINDING_FRAME 0
#define DE_BINDING_ENV 1
#define DE_BINDING_PYRAMID 2
#define DE_BINDING_PYRAMID_RECTS 3
#define DE_BINDING_ROUGHNESS_TEX 0
#define DE_BINDING_MATERIAL 1       // MaterialParams
#define DE_BINDING_NORMAL_TEX 2     // normal map (RGB linear)
#define DE_BINDING_BASECOLOR_TEX 3  // base colour (linear after the sampler)
// prefilter.comp's set 1 (set 0 is the frame's, for the environment).
#define DE_BINDING_PREFILTER_ATLAS 0       // rgba32f storage image: the pyramid's atlas, written
#define DE_BINDING_PREFILTER_RING_NODES 1  // storage buffer: nodes per ring for every node row, read
// present.frag's set 0.
#define DE_BINDING_PRESENT_TARGET 0  // the image tone-mapped (the renderer's HDR target, or the preview's)

// Specialisation constants of shade.frag (renderer/gpu/pipelines.h): fixed per pipeline, so a pixel pays only
// for the code its draw uses (lavapipe runs both sides of a branch on a uniform).
#define DE_SPEC_METHOD 0      // DE_METHOD_*
#define DE_SPEC_NORMAL_MAP 1  // bool: the draw's material has a normal map and normal maps are on
#define DE_SPEC_TINT 2        // bool: --tint basecolor
#define DE_SPEC_UV1 3         // bool: the draw has a second UV set (TEXCOORD_1, read by some texture of its material)
#define DE_SPEC_VIEW 5        // DE_VIEW_*: the shading or a debug view (no estimator runs then)
// ... of background.frag (DE_SPEC_METHOD too: the estimator of the blurred background).
#define DE_SPEC_BACKGROUND_BLUR 4   // DE_BACKGROUND_*: sharp, or the kernel at T about the view ray
#define DE_BACKGROUND_SHARP 0u      // the environment along the view ray
#define DE_BACKGROUND_BLURRED 1u    // --background-roughness T > 0 through the estimator (DE_SPEC_METHOD)
#define DE_BACKGROUND_ONE_LEVEL 2u  // ... prefiltered with T's own level built: one lookup in it (weight 0)
// ... of present.frag (app/viewer/presenter.cpp), the same reason.
#define DE_PRESENT_SPEC_STRETCH 0          // bool: the target is smaller than the swapchain (preview): bilinear
#define DE_PRESENT_SPEC_ENCODE_SRGB 1      // bool: UNORM swapchain, the shader encodes sRGB
#define DE_PRESENT_SPEC_TONEMAP 2          // DE_TONEMAP_*
#define DE_PRESENT_SPEC_STRETCH_DISPLAY 3  // bool: the preview's second half, an already tone-mapped image

// The roughness pyramid: at most this many levels (level 0, t = 0, is the environment itself): room for the
// levels of every t (19-27 for a 1024x512 map) beside a scene's own (kernel.glsl finds its two levels in
// log2 of this many steps).
#define DE_PYRAMID_MAX_LEVELS 64
#define DE_PYRAMID_SEARCH_STEPS 6

// Per-frame parameters: uniform buffer at set 0, binding DE_BINDING_FRAME.
struct FrameParams {
  mat4 viewProj;     // world -> clip (Vulkan clip space, y down, depth 0..1)
  mat4 invViewProj;  // clip -> world, for background view rays
  vec4 cameraPos;    // xyz: eye position in world space
  vec4 env;          // x: width, y: height of mip 0, z: mip levels, w: luminance clamp (0 = off)
  vec4 roughness;    // x: checker A, y: checker B, z: checker squares per UV unit, w: uniform t
  uvec4 sampling;    // x: samples per pixel, y: method (DE_METHOD_*), z: seed, w: roughness source
  // x: DE_FLAG_* bits, y: the blurred background's pyramid levels k0 | k1 << 16 (prefiltered: T's bracket, found
  // once per frame), z: target width, w: target height
  uvec4 flags;
  // x: cos rho, y: sin rho of the environment rotation about +Y (kernel.glsl envFromWorld); z: the background's
  // roughness T (--background-roughness; kernel.glsl shadeBackground); w: the weight of level k1 of flags.y
  vec4 envRotation;
};

// The roughness pyramid's levels: uniform buffer at set 0, binding DE_BINDING_PYRAMID_RECTS. Level 0 is the
// environment itself (t = 0), texel-centred like the environment; levels k >= 1 are node grids, node (j, i)
// at (u, v) = (j / W, i / H), i = 0 .. H, stored at atlas texel (x0 + j, y0 + i) for j = 0 .. W (column W
// repeats column 0). Every level has a one-texel margin that repeats the texels across the u wrap and the
// edge rows, so bilinear lookups need no code for the seam or the poles (renderer/cpu/pyramid.h).
struct PyramidParams {
  vec4 info;                          // x: levels n (level 0 included; 0: none), y: atlas width, z: height
  vec4 rect[DE_PYRAMID_MAX_LEVELS];   // normalised atlas coordinate of (u, v): xy + uv * zw
  vec4 level[DE_PYRAMID_MAX_LEVELS];  // x: roughness t (ascending), y: W, z: H (node grid; level 0: texels)
  vec4 node[DE_PYRAMID_MAX_LEVELS];   // xy: atlas texel of node (0, 0) (levels k >= 1)
};

// Push constants of the prefilter compute shader (the GPU build): one band of rows of one level.
struct PrefilterParams {
  vec4 rect;    // xy: atlas texel of node (0, 0); zw: node grid W, H
  vec4 kernel;  // x: roughness t, y: quadrature density, z: first row of this band, w: rings
  vec4 source;  // x: environment width, y: height (level 0)
};

// Push constants of present.frag: the tone-map pass into the window (app/viewer/presenter.cpp).
struct PresentParams {
  vec4 display;  // x: exposure scale (2^EV)
  uvec4 mode;    // x: DE_TONEMAP_*, y: 1 = encode sRGB (UNORM swapchain), 0 = linear (SRGB swapchain), zw: size
};

// Per-material parameters: uniform buffer at set 1, binding DE_BINDING_MATERIAL. Each texture slot's
// KHR_texture_transform as two rows: uv' = (dot(row[0].xyz, (u, v, 1)), dot(row[1].xyz, (u, v, 1))).
struct MaterialParams {
  vec4 roughnessUv[2];
  vec4 normalUv[2];
  vec4 baseColorUv[2];
  vec4 baseColor;  // baseColorFactor, linear RGBA
  vec4 normal;     // x: normalTexture.scale
  vec4 texCoord;   // x, y, z: the UV set the roughness, normal, base colour texture reads (1: TEXCOORD_1, else 0)
  vec4 roughness;  // x: offset of t with a roughness texture, t = x + factor x texel (spec-gloss; else 0)
};

// Per-draw parameters: push constants.
struct DrawParams {
  vec4 material;  // x: roughness factor, y: 1 if a roughness texture is bound, z: 1 if the mesh has UVs
  vec4 center;    // xyz: centre of the mesh's bounds, for the spherical fallback UV mapping
  uvec4 frame;    // x: frame index (decorrelates samples between accumulated frames)
};

#ifdef __cplusplus
}  // namespace diffenv::gpu

#define DE_CHECK_MEMBER(T, m)                                                                   \
  static_assert(offsetof(diffenv::gpu::T, m) % 16 == 0 && sizeof(diffenv::gpu::T::m) % 16 == 0, \
                #T "." #m " breaks the std140 = C++ layout rule")
DE_CHECK_MEMBER(FrameParams, viewProj);
DE_CHECK_MEMBER(FrameParams, invViewProj);
DE_CHECK_MEMBER(FrameParams, cameraPos);
DE_CHECK_MEMBER(FrameParams, env);
DE_CHECK_MEMBER(FrameParams, roughness);
DE_CHECK_MEMBER(FrameParams, sampling);
DE_CHECK_MEMBER(FrameParams, flags);
DE_CHECK_MEMBER(FrameParams, envRotation);
DE_CHECK_MEMBER(PyramidParams, info);
DE_CHECK_MEMBER(PyramidParams, rect);
DE_CHECK_MEMBER(PyramidParams, level);
DE_CHECK_MEMBER(PyramidParams, node);
DE_CHECK_MEMBER(PrefilterParams, rect);
DE_CHECK_MEMBER(PrefilterParams, kernel);
DE_CHECK_MEMBER(PrefilterParams, source);
DE_CHECK_MEMBER(PresentParams, display);
DE_CHECK_MEMBER(PresentParams, mode);
DE_CHECK_MEMBER(MaterialParams, roughnessUv);
DE_CHECK_MEMBER(MaterialParams, normalUv);
DE_CHECK_MEMBER(MaterialParams, baseColorUv);
DE_CHECK_MEMBER(MaterialParams, baseColor);
DE_CHECK_MEMBER(MaterialParams, normal);
DE_CHECK_MEMBER(MaterialParams, texCoord);
DE_CHECK_MEMBER(MaterialParams, roughness);
DE_CHECK_MEMBER(DrawParams, material);
DE_CHECK_MEMBER(DrawParams, center);
DE_CHECK_MEMBER(DrawParams, frame);
static_assert(sizeof(diffenv::gpu::DrawParams) <= 128, "push constants must fit the guaranteed 128 bytes");
static_assert(sizeof(diffenv::gpu::FrameParams) == 2 * sizeof(glm::mat4) + 6 * sizeof(glm::vec4),
              "FrameParams has padding");
#endif

#endif  // DE_SHADING_PARAMS_H
