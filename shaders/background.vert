// background.vert — one triangle covering the screen at the far plane (depth exactly 1), with the
// homogeneous world points of its corners on the near and far planes: they are linear in screen space,
// so the interpolated values are exact and the fragment shader needs no matrix products.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

layout(std140, set = 0, binding = DE_BINDING_FRAME) uniform FrameBlock { FrameParams frame; };

layout(location = 0) noperspective out vec4 outNear;
layout(location = 1) noperspective out vec4 outFar;

void main() {
  vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
  vec2 ndc = p * 2.0 - 1.0;
  outNear = frame.invViewProj * vec4(ndc, 0.0, 1.0);
  outFar = frame.invViewProj * vec4(ndc, 1.0, 1.0);
  gl_Position = vec4(ndc, 1.0, 1.0);
}
