// scene.cpp — the built-in sphere and bounds bookkeeping.
#include "renderer/core/scene.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace diffenv {

Scene makeSphereScene(int segments, int rings) {
  Scene scene;
  scene.name = "sphere";
  scene.content = {true, true};  // nothing more to load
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
    // Exact poles and seam: sin(pi) is 1.2e-16, not 0, and the duplicated column at u = 1 would sit 2.4e-16
    // from the one at u = 0, cracks a ray through x = 0 or the south pole slips through (docs/numerics.md).
    const double sp = (j == 0 || j == rings) ? 0.0 : std::sin(polar);
    for (int i = 0; i <= segments; ++i) {
      double u = double(i) / segments;
      double phi = (double(i % segments) / segments - 0.5) * 2.0 * pi;
      glm::dvec3 p(sp * std::sin(phi), std::cos(polar), -sp * std::cos(phi));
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

uint16_t srgbToLinear16(uint8_t code) {
  static const auto table = [] {
    std::array<uint16_t, 256> t{};
    for (int i = 0; i < 256; ++i) {
      const double c = i / 255.0, linear = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
      t[size_t(i)] = uint16_t(std::lround(linear * 65535.0));
    }
    return t;
  }();
  return table[code];
}

void updateBounds(Scene& scene) {
  scene.bounds = Bounds{};
  for (Primitive& prim : scene.primitives) {
    prim.bounds = Bounds{};
    for (const Vertex& v : prim.vertices) prim.bounds.add(v.position);
    scene.bounds.add(prim.bounds);
  }
  // In double: squared distances of float positions beyond ~1.8e19 overflow float (the radius itself fits).
  const glm::dvec3 c = scene.bounds.center();
  double r2 = 0.0;
  for (const Primitive& prim : scene.primitives)
    for (const Vertex& v : prim.vertices)
      r2 = std::max(r2, glm::dot(glm::dvec3(v.position) - c, glm::dvec3(v.position) - c));
  scene.radius = float(std::sqrt(r2));
}

}  // namespace diffenv
