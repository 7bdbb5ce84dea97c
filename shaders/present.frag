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

layout(set = 0, binding = DE_BINDING_PRESENT_TARGET) uniform sampler2D hdrTarget;
layout(push_constant) uniform PresentBlock { PresentParams present; };

// Specialised per pipeline, not branched on the push constant: lavapipe runs both sides of every
// branch, and a full-size pass of every tone curve, both fetches and the sRGB encode was most of a
// window frame (docs/performance.md, "Window frame").
layout(constant_id = DE_PRESENT_SPEC_STRETCH) const bool kStretch = false;  // the target is smaller than the swapchain (preview)
layout(constant_id = DE_PRESENT_SPEC_ENCODE_SRGB) const bool kEncodeSrgb = true;  // UNORM swapchain: encode here
layout(constant_id = DE_PRESENT_SPEC_TONEMAP) const uint kTonemap = DE_TONEMAP_ACES;
// The preview's second half: the target was tone-mapped at its own size into an 8-bit image of the
// swapchain's kind (encoded values for a UNORM one, linear for an sRGB one): only stretch it.
layout(constant_id = DE_PRESENT_SPEC_STRETCH_DISPLAY) const bool kStretchDisplay = false;

layout(location = 0) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  // Same size (the usual case): the exact texel, as a headless render would write it. Else (preview
  // scale, resizing): a bilinear stretch.
  vec3 c = kStretch ? textureLod(hdrTarget, inUv, 0.0).rgb : texelFetch(hdrTarget, ivec2(gl_FragCoord.xy), 0).rgb;
  if (kStretchDisplay) {
    outColor = vec4(c, 1.0);
    return;
  }
  vec3 d = kEncodeSrgb ? displayColor(c, present.display.x, kTonemap) : tonemap(c * present.display.x, kTonemap);
  outColor = vec4(d, 1.0);
}
