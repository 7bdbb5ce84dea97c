// scene.cpp — the built-in sphere and bounds bookkeeping.
#include "renderer/scene.h"

#include <algorithm>
#include <cmath>

namespace diffenv {

Scene makeSphereScene(int segments, int rings) {
  Scene scene;
  scene.name = "sphere";
  Material material;
  material.roughnessFactor = 0.25f;
  scene.materials.push_back(material);

  Primitive prim;
  prim.material = 0;
  prim.hasUv = true;
  const double pi = 3.14159265358979323846;
  // (segments + 1) x (rings + 1) grid: the seam column is duplicated so UVs run 0..1 without a jump.
  for (int j = 0; j <= rings; ++j) {
    double v = double(j) / rings;
    double polar = v * pi;
    for (int i = 0; i <= segments; ++i) {
      double u = double(i) / segments;
      double phi = (u - 0.5) * 2.0 * pi;
      glm::dvec3 p(std::sin(polar) * std::sin(phi), std::cos(polar), -std::sin(polar) * std::cos(phi));
      Vertex vert;
      vert.position = glm::vec3(p);
      vert.normal = glm::vec3(p);
      vert.uv = glm::vec2(float(u), float(v));
      prim.vertices.push_back(vert);
    }
  }
  const int stride = segments + 1;
  for (int j = 0; j < rings; ++j) {
    for (int i = 0; i < segments; ++i) {
      uint32_t a = j * stride + i, b = a + 1, c = a + stride, d = c + 1;
      // Counter-clockwise seen from outside; the triangles that would be degenerate at the poles are skipped.
      if (j != 0) prim.indices.insert(prim.indices.end(), {a, b, c});
      if (j != rings - 1) prim.indices.insert(prim.indices.end(), {b, d, c});
    }
  }
  scene.primitives.push_back(std::move(prim));
  updateBounds(scene);
  return scene;
}

void updateBounds(Scene& scene) {
  scene.bounds = Bounds{};
  for (Primitive& prim : scene.primitives) {
    prim.bounds = Bounds{};
    for (const Vertex& v : prim.vertices) prim.bounds.add(v.position);
    scene.bounds.add(prim.bounds);
  }
  const glm::vec3 c = scene.bounds.center();
  float r2 = 0.0f;
  for (const Primitive& prim : scene.primitives)
    for (const Vertex& v : prim.vertices) r2 = std::max(r2, glm::dot(v.position - c, v.position - c));
  scene.radius = std::sqrt(r2);
}

}  // namespace diffenv
