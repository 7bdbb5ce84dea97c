// background.frag — the environment seen along each pixel's view ray, where no surface was drawn.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

layout(std140, set = 0, binding = DE_BINDING_FRAME) uniform FrameBlock { FrameParams frame; };

#include "lookups.glsl"
#include "kernel.glsl"

layout(location = 0) out vec4 outColor;

void main() {
  vec2 ndc = gl_FragCoord.xy / vec2(frame.flags.z, frame.flags.w) * 2.0 - 1.0;
  vec4 nearP = frame.invViewProj * vec4(ndc, 0.0, 1.0);
  vec4 farP = frame.invViewProj * vec4(ndc, 1.0, 1.0);
  vec3 dir = safeDirection(farP.xyz / farP.w - nearP.xyz / nearP.w, vec3(0.0, 0.0, -1.0));  // docs/numerics.md
  vec3 c = (frame.flags.x & DE_FLAG_BACKGROUND) != 0u ? envLookup(dir, 0.0) : vec3(0.0);
  outColor = vec4(c, (frame.flags.x & DE_FLAG_BACKGROUND) != 0u ? 1.0 : 0.0);  // alpha: opaque unless no background
}
