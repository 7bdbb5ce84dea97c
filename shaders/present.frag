// present.frag — tone-maps the renderer's HDR target into the swapchain image with kernel.glsl's displayColor.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

// kernel.glsl asks its includer for the environment lookups; the presenter only uses its display part.
#define real float
vec3 envLookup(vec3 dir, real lod) { return vec3(0.0); }
uint pyramidLevels() { return 1u; }
real pyramidT(uint k) { return 0.0; }
vec4 pyramidGrid(uint k) { return vec4(1.0); }
vec3 pyramidSample(vec2 uv, uint k) { return vec3(0.0); }
vec3 pyramidNode(uint k, int j, int i) { return vec3(0.0); }
#include "kernel.glsl"

// The tone curve, DE_TONEMAP_*, fixed per pipeline (app/viewer/presenter.cpp) as shade.frag's estimator is:
// lavapipe runs every side of a branch, so a uniform choice would cost all five curves per pixel.
layout(constant_id = 0) const uint kTonemap = DE_TONEMAP_ACES;

layout(set = 0, binding = 0) uniform sampler2D hdrTarget;
layout(push_constant) uniform PresentBlock {
  vec4 display;  // x: exposure scale (2^EV)
  uvec4 mode;    // x: DE_TONEMAP_* (kTonemap is the one drawn), y: 1 = encode sRGB here (UNORM swapchain), 0 = linear (SRGB swapchain), zw: output size
} pc;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  // Same size (the usual case): the exact texel, as a headless render would write it. Else (preview
  // scale, resizing): a bilinear stretch.
  ivec2 size = textureSize(hdrTarget, 0);
  vec3 c = size == ivec2(pc.mode.zw) ? texelFetch(hdrTarget, ivec2(gl_FragCoord.xy), 0).rgb
                                     : textureLod(hdrTarget, inUv, 0.0).rgb;
  vec3 d = pc.mode.y != 0u ? displayColor(c, pc.display.x, kTonemap) : tonemap(c * pc.display.x, kTonemap);
  outColor = vec4(d, 1.0);
}
