// shade.frag — the paper's diffused environment lookup for every visible surface pixel.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

layout(std140, set = 0, binding = DE_BINDING_FRAME) uniform FrameBlock { FrameParams frame; };
layout(set = 1, binding = DE_BINDING_ROUGHNESS_TEX) uniform sampler2D roughnessTex;
layout(push_constant) uniform DrawBlock { DrawParams draw; };
// The estimator, DE_METHOD_*, fixed per pipeline (renderer/gpu/pipelines.h): the compiler keeps only its code.
layout(constant_id = 0) const uint kMethod = DE_METHOD_PAPER;

#include "lookups.glsl"
#include "kernel.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
layout(location = 0) out vec4 outColor;

void main() {
  vec3 v = safeDirection(inPosition - frame.cameraPos.xyz, vec3(0.0, 0.0, -1.0));  // no overflow: docs/numerics.md
  vec3 n = safeNormalize(inNormal, -v);
  if (!gl_FrontFacing) n = -n;  // double-sided materials: the back face's normal
  vec2 uv = draw.material.z > 0.5 ? inUv : fallbackUv(inPosition, draw.center.xyz);
  float materialT = draw.material.x;
  if (draw.material.y > 0.5) materialT *= textureLod(roughnessTex, uv, 0.0).r;
  float t = surfaceRoughness(frame.sampling.w, frame.roughness, materialT, uv);
  uint pixel = pixelSeed(uint(gl_FragCoord.x), uint(gl_FragCoord.y), frame.sampling.z);
  vec3 c = shadeDiffused(n, v, t, kMethod, pixel, draw.frame.x, frame.sampling.x, frame.env.w,
                         frame.env.x, frame.env.y, frame.envRotation.xy);
  outColor = vec4(c, 1.0);
}
