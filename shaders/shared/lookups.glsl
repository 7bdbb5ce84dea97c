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

uint pyramidLevels() {
  return uint(pyramid.info.x);
}

real pyramidT(uint k) {
  return pyramid.level[k].x;
}

vec4 pyramidGrid(uint k) {
  return vec4(pyramid.level[k].y, pyramid.level[k].z, 0.0, 0.0);
}

// Bilinear lookup of level k in the atlas: the margins make u wrap and v clamp (shading_params.h).
vec3 pyramidSample(vec2 uv, uint k) {
  vec4 r = pyramid.rect[k];
  return textureLod(pyramidTex, r.xy + uv * r.zw, 0.0).rgb;
}

// Node (j mod W, i) of level k >= 1.
vec3 pyramidNode(uint k, int j, int i) {
  int w = int(pyramid.level[k].y);
  int x = j - w * int(floor(float(j) / float(w)));
  return texelFetch(pyramidTex, ivec2(pyramid.node[k].xy) + ivec2(x, i), 0).rgb;
}

#endif  // DE_LOOKUPS_GLSL
