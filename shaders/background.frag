// background.frag — the environment seen along each pixel's view ray, where no surface was drawn.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

layout(std140, set = 0, binding = DE_BINDING_FRAME) uniform FrameBlock { FrameParams frame; };

#include "lookups.glsl"
#include "kernel.glsl"

layout(location = 0) noperspective in vec4 inNear;  // invViewProj * (ndc, 0, 1), interpolated (background.vert)
layout(location = 1) noperspective in vec4 inFar;   // invViewProj * (ndc, 1, 1)
layout(location = 0) out vec4 outColor;

void main() {
  vec4 nearP = inNear, farP = inFar;
  vec3 dir = safeDirection(farP.xyz / farP.w - nearP.xyz / nearP.w, vec3(0.0, 0.0, -1.0));  // docs/numerics.md
  vec3 c = (frame.flags.x & DE_FLAG_BACKGROUND) != 0u ? envLookup(envFromWorld(dir, frame.envRotation.xy), 0.0)
                                                      : vec3(0.0);
  outColor = vec4(c, (frame.flags.x & DE_FLAG_BACKGROUND) != 0u ? 1.0 : 0.0);  // alpha: opaque unless no background
}
