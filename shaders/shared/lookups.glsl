// lookups.glsl — the GPU side of the lookups kernel.glsl asks its includer for (the CPU side is in renderer/).
#ifndef DE_LOOKUPS_GLSL
#define DE_LOOKUPS_GLSL

#define real float

layout(set = 0, binding = DE_BINDING_ENV) uniform sampler2D envTex;
layout(set = 0, binding = DE_BINDING_PYRAMID) uniform sampler2DArray pyramidTex;

vec2 dirToLatLong(vec3 d);

// Bilinear lookup at a mip level; u repeats across the seam, explicit LOD so no 2x2-quad derivatives.
vec3 envLookup(vec3 dir, real lod) {
  return textureLod(envTex, dirToLatLong(dir), lod).rgb;
}

// The roughness pyramid: layer i holds the environment prefiltered at roughness i / (layers - 1).
vec3 pyramidLookup(vec3 axis, real t) {
  vec2 uv = dirToLatLong(axis);
  real layer = t * real(textureSize(pyramidTex, 0).z - 1);
  real l0 = floor(layer);
  vec3 a = textureLod(pyramidTex, vec3(uv, l0), 0.0).rgb;
  vec3 b = textureLod(pyramidTex, vec3(uv, min(l0 + 1.0, real(textureSize(pyramidTex, 0).z - 1))), 0.0).rgb;
  return mix(a, b, layer - l0);
}

#endif  // DE_LOOKUPS_GLSL
