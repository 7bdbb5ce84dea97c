// lookups.glsl — the GPU side of the lookups kernel.glsl asks its includer for (the CPU side is in renderer/).
#ifndef DE_LOOKUPS_GLSL
#define DE_LOOKUPS_GLSL

#define real float

layout(set = 0, binding = DE_BINDING_ENV) uniform sampler2D envTex;
layout(set = 0, binding = DE_BINDING_PYRAMID) uniform sampler2D pyramidTex;
layout(std140, set = 0, binding = DE_BINDING_PYRAMID_RECTS) uniform PyramidBlock { PyramidParams pyramid; };

vec2 dirToLatLong(vec3 d);

// Bilinear lookup at a mip level; u repeats across the seam, explicit LOD so no 2x2-quad derivatives.
vec3 envLookup(vec3 dir, real lod) {
  return textureLod(envTex, dirToLatLong(dir), lod).rgb;
}

real pyramidLevel(real t, real n);
real pyramidRoughness(real k, real n);

// Bilinear lookup of pyramid level k >= 1 in the atlas: the border makes u wrap and v clamp.
vec3 pyramidLevelLookup(vec2 uv, uint k) {
  vec4 r = pyramid.rect[k];
  vec2 texel = vec2(r.x + 1.0 + uv.x * r.z, r.y + 1.0 + uv.y * r.w);
  return textureLod(pyramidTex, texel / vec2(pyramid.info.y, pyramid.info.z), 0.0).rgb;
}

// The prefiltered kernel at axis b and roughness t: linear in t between the two levels around it
// (level 0 is the environment itself).
vec3 pyramidLookup(vec3 axis, real t) {
  real n = pyramid.info.x;
  vec2 uv = dirToLatLong(axis);
  real level = min(pyramidLevel(t, n), n - 1.0);
  uint k0 = uint(floor(level));
  uint k1 = min(k0 + 1u, uint(n) - 1u);
  real t0 = pyramidRoughness(real(k0), n);
  real t1 = pyramidRoughness(real(k1), n);
  real w = t1 > t0 ? clamp((t - t0) / (t1 - t0), 0.0, 1.0) : 0.0;
  vec3 a = k0 == 0u ? envLookup(axis, 0.0) : pyramidLevelLookup(uv, k0);
  vec3 b = pyramidLevelLookup(uv, k1);
  return mix(a, b, w);
}

#endif  // DE_LOOKUPS_GLSL
