// background.frag — the environment seen along each pixel's view ray, where no surface was drawn: sharp, or
// blurred by the paper's kernel at the background's roughness T about the view ray (--background-roughness).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

layout(std140, set = 0, binding = DE_BINDING_FRAME) uniform FrameBlock { FrameParams frame; };
layout(push_constant) uniform DrawBlock { DrawParams draw; };
// Fixed per pipeline (renderer/gpu/pipelines.h): the sharp background, or the blurred one with its estimator
// (the side's, as the model's pixels), so a sharp background pays nothing for the kernel's code.
layout(constant_id = DE_SPEC_METHOD) const uint kMethod = DE_METHOD_PAPER;
layout(constant_id = DE_SPEC_BACKGROUND_BLUR) const uint kBackground = DE_BACKGROUND_SHARP;

#include "lookups.glsl"
#include "kernel.glsl"

layout(location = 0) noperspective in vec4 inNear;  // invViewProj * (ndc, 0, 1), interpolated (background.vert)
layout(location = 1) noperspective in vec4 inFar;   // invViewProj * (ndc, 1, 1)
layout(location = 0) out vec4 outColor;

void main() {
  vec4 nearP = inNear, farP = inFar;
  vec3 dir = safeDirection(farP.xyz / farP.w - nearP.xyz / nearP.w, vec3(0.0, 0.0, -1.0));  // docs/numerics.md
  if (kBackground == DE_BACKGROUND_ONE_LEVEL) {  // T is a level of the pyramid: the pair's weight is 0
    vec2 uv = dirToLatLong(envFromWorld(dir, frame.envRotation.xy));
    outColor = vec4(pyramidSample(uv, frame.flags.y & 0xFFFFu), 1.0);
    return;
  }
  if (kBackground == DE_BACKGROUND_BLURRED && kMethod == DE_METHOD_PREFILTERED) {  // T's pair, found once per frame
    vec3 b = envFromWorld(dir, frame.envRotation.xy);
    outColor = vec4(pyramidPair(b, frame.flags.y & 0xFFFFu, frame.flags.y >> 16u, frame.envRotation.w), 1.0);
    return;
  }
  if (kBackground == DE_BACKGROUND_BLURRED) {  // drawn only with the background on and T > 0 (renderer.cpp)
    uint pixel = pixelSeed(uint(gl_FragCoord.x), uint(gl_FragCoord.y), frame.sampling.z);
    outColor = vec4(shadeBackground(dir, frame.envRotation.z, kMethod, pixel, draw.frame.x, frame.sampling.x,
                                    frame.env.w, frame.env.x, frame.env.y, frame.envRotation.xy),
                    1.0);
    return;
  }
  vec3 c = (frame.flags.x & DE_FLAG_BACKGROUND) != 0u ? envLookup(envFromWorld(dir, frame.envRotation.xy), 0.0)
                                                      : vec3(0.0);
  outColor = vec4(c, (frame.flags.x & DE_FLAG_BACKGROUND) != 0u ? 1.0 : 0.0);  // alpha: opaque unless no background
}
