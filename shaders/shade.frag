// shade.frag — the paper's diffused environment lookup for every visible surface pixel.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

layout(std140, set = 0, binding = DE_BINDING_FRAME) uniform FrameBlock { FrameParams frame; };
layout(set = 1, binding = DE_BINDING_ROUGHNESS_TEX) uniform sampler2D roughnessTex;
layout(std140, set = 1, binding = DE_BINDING_MATERIAL) uniform MaterialBlock { MaterialParams material; };
layout(set = 1, binding = DE_BINDING_NORMAL_TEX) uniform sampler2D normalTex;
layout(set = 1, binding = DE_BINDING_BASECOLOR_TEX) uniform sampler2D baseColorTex;
layout(push_constant) uniform DrawBlock { DrawParams draw; };
// Fixed per pipeline (renderer/gpu/pipelines.h), so the compiler keeps only the code a draw uses: the
// estimator (DE_METHOD_*), the normal map (this draw's material has one, normal maps on), the tint, the view.
layout(constant_id = DE_SPEC_METHOD) const uint kMethod = DE_METHOD_PAPER;
layout(constant_id = DE_SPEC_NORMAL_MAP) const bool kNormalMap = false;
layout(constant_id = DE_SPEC_TINT) const bool kTint = false;
layout(constant_id = DE_SPEC_UV1) const bool kUv1 = false;
layout(constant_id = DE_SPEC_VIEW) const uint kView = DE_VIEW_SHADED;  // a debug view: no estimator, no tint

#include "lookups.glsl"
#include "kernel.glsl"

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
layout(location = 3) in vec4 inTangent;
layout(location = 4) in vec2 inUv1;
layout(location = 0) out vec4 outColor;

void main() {
  vec3 v = safeDirection(inPosition - frame.cameraPos.xyz, vec3(0.0, 0.0, -1.0));  // no overflow: docs/numerics.md
  vec3 n = safeNormalize(inNormal, -v);
  vec2 uv = draw.material.z > 0.5 ? inUv : fallbackUv(inPosition, draw.center.xyz);
  // Each texture reads the UV set it names: TEXCOORD_1 where the draw has it (kUv1), else TEXCOORD_0. A
  // select per slot, no branch.
  vec2 uv1 = kUv1 ? inUv1 : uv;
  bvec3 second = greaterThan(material.texCoord.xyz, vec3(0.5));
  vec2 uvR = mix(uv, uv1, bvec2(second.x)), uvN = mix(uv, uv1, bvec2(second.y)), uvB = mix(uv, uv1, bvec2(second.z));
  if (kNormalMap) {
    vec3 texel = textureLod(normalTex, transformUv(material.normalUv[0], material.normalUv[1], uvN), 0.0).rgb;
    n = perturbNormal(n, inTangent, texel, material.normal.x);
  }
  if (!gl_FrontFacing) n = -n;  // double-sided materials: the back face's normal (its whole tangent frame)
  float materialT = draw.material.x;
  if (draw.material.y > 0.5) {
    vec2 at = transformUv(material.roughnessUv[0], material.roughnessUv[1], uvR);
    materialT = material.roughness.x + materialT * textureLod(roughnessTex, at, 0.0).r;  // offset: spec-gloss
  }
  float t = surfaceRoughness(frame.sampling.w, frame.roughness, materialT, uv);
  if (kView != DE_VIEW_SHADED) {  // what the kernel would be handed here (--view)
    outColor = vec4(debugViewColor(kView, t, n, uv), 1.0);
    return;
  }
  uint pixel = pixelSeed(uint(gl_FragCoord.x), uint(gl_FragCoord.y), frame.sampling.z);
  vec3 c = shadeDiffused(n, v, t, kMethod, pixel, draw.frame.x, frame.sampling.x, frame.env.w,
                         frame.env.x, frame.env.y, frame.envRotation.xy);
  if (kTint) {
    vec4 texel = textureLod(baseColorTex, transformUv(material.baseColorUv[0], material.baseColorUv[1], uvB), 0.0);
    c = tintReflection(c, material.baseColor, texel);
  }
  outColor = vec4(c, 1.0);
}
