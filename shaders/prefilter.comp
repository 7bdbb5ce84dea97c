// prefilter.comp — one level of the roughness pyramid: the paper's kernel integrated at every texel's axis.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

#include "lookups.glsl"
#include "kernel.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 1, binding = 0, rgba16f) uniform writeonly image2D atlas;
layout(push_constant) uniform PrefilterBlock { PrefilterParams level; };

void main() {
  // The dispatch covers the interior and its one-texel border; border texels repeat the texel they
  // stand for (u wraps around, v clamps), computed here rather than copied afterwards.
  ivec2 g = ivec2(gl_GlobalInvocationID.xy) + ivec2(0, int(level.source.z));  // a band of rows at a time
  int w = int(level.rect.z), h = int(level.rect.w);
  if (g.x >= w + 2 || g.y >= h + 2) return;
  int x = (g.x - 1 + w) % w;
  int y = clamp(g.y - 1, 0, h - 1);
  vec3 axis = latLongToDir(vec2((float(x) + 0.5) / float(w), (float(y) + 0.5) / float(h)));
  vec3 c = prefilterKernel(axis, level.kernel.x, uint(level.kernel.y), uint(level.kernel.z), level.source.y,
                           level.kernel.w);
  imageStore(atlas, ivec2(level.rect.x, level.rect.y) + g, vec4(c, 1.0));
}
