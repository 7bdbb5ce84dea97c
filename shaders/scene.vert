// scene.vert — world-space vertices to clip space; shared by the depth prepass and the shading pass.
#version 460
#extension GL_GOOGLE_include_directive : require
#include "shading_params.h"

layout(std140, set = 0, binding = DE_BINDING_FRAME) uniform FrameBlock { FrameParams frame; };

layout(location = 0) in vec3 inPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec2 inUv;
// Normal-mapped draws read Primitive::tangents here; the others a constant (a zero-stride binding), and their
// fragment shader, specialised without normal maps, never reads it.
layout(location = 3) in vec4 inTangent;
// TEXCOORD_1 of draws whose material reads it; the others a constant, which their fragment shader,
// specialised without it (DE_SPEC_UV1), never reads.
layout(location = 4) in vec2 inUv1;

layout(location = 0) out vec3 outPosition;
layout(location = 1) out vec3 outNormal;
layout(location = 2) out vec2 outUv;
layout(location = 3) out vec4 outTangent;
layout(location = 4) out vec2 outUv1;

// The depth prepass and the shading pass run this same module, so their depths agree for the EQUAL
// test. (`invariant gl_Position` would say so, but glslang puts the decoration on a gl_PerVertex member,
// which the SPIR-V validator rejects.)

void main() {
  outPosition = inPosition;
  outNormal = inNormal;
  outUv = inUv;
  outTangent = inTangent;
  outUv1 = inUv1;
  gl_Position = frame.viewProj * vec4(inPosition, 1.0);
}
