// background.vert — one triangle covering the screen at the far plane (depth exactly 1).
#version 460

void main() {
  vec2 p = vec2(float((gl_VertexIndex << 1) & 2), float(gl_VertexIndex & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
}
