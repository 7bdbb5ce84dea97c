// prefilter.comp — the GPU build of one pyramid level: the kernel's quadrature at every node (kernel.glsl).
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

#include "lookups.glsl"
#include "kernel.glsl"

layout(local_size_x = 8, local_size_y = 8) in;
layout(set = 1, binding = DE_BINDING_PREFILTER_ATLAS, rgba32f) uniform writeonly image2D atlas;
// Nodes per ring for every node row (rows x rings), from prefilterRingNodes on the CPU: a count is a
// ceiling, and float and double must not round one differently (renderer/gpu/pyramid.cpp).
layout(std430, set = 1, binding = DE_BINDING_PREFILTER_RING_NODES) readonly buffer RingNodes { uint ringNodes[]; };
layout(push_constant) uniform PrefilterBlock { PrefilterParams level; };

void main() {
  // The dispatch covers the W + 1 node columns and H + 1 node rows with their one-texel margin; a margin
  // texel is the node it stands for (u wraps, v clamps), computed here rather than copied afterwards.
  ivec2 g = ivec2(gl_GlobalInvocationID.xy) + ivec2(0, int(level.kernel.z));  // a band of rows at a time
  int w = int(level.rect.z), h = int(level.rect.w);
  if (g.x >= w + 3 || g.y >= h + 3) return;
  int j = g.x - 1;
  int i = clamp(g.y - 1, 0, h);
  int jn = j - w * int(floor(float(j) / float(w)));  // node column, 0 .. W - 1
  real t = level.kernel.x;
  uint rings = uint(level.kernel.w);
  Frame f = nodeFrame(vec2(float(jn) / float(w), float(i) / float(h)));
  vec3 sum = vec3(0.0);
  for (uint m = 0u; m < rings; ++m) {
    real a = prefilterRingAngle(t, m, rings);
    sum += prefilterRing(f, sin(a), cos(a), ringNodes[uint(i) * rings + m]);
  }
  imageStore(atlas, ivec2(level.rect.xy) + ivec2(j, g.y - 1), vec4(sum / real(rings), 1.0));
}
