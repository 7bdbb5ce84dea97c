// bvh.h — a BVH over a scene's world-space triangles with watertight closest-hit ray queries in double.
#pragma once
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "renderer/core/scene.h"

namespace diffenv {

struct RayQuery {
  glm::dvec3 origin{0.0};
  glm::dvec3 direction{0.0, 0.0, -1.0};  // need not be unit length; t is in units of |direction|
  double tMin = 0.0;                     // hits with tMin < t < tMax count
  double tMax = std::numeric_limits<double>::infinity();
  // The rasteriser culls back faces unless Material::doubleSided: such a face is transparent and the
  // ray goes on. false: every face is hit.
  bool cullSingleSidedBackFaces = true;
};

struct BvhHit {
  int primitive = -1;      // index into Scene::primitives, -1: no hit
  int triangle = -1;       // triangle within the primitive: vertices indices[3 * triangle + 0..2]
  double t = 0.0;          // hit point origin + t * direction
  double b1 = 0.0;         // barycentric weight of vertex 1 (vertex 0 has 1 - b1 - b2)
  double b2 = 0.0;         // barycentric weight of vertex 2
  bool frontFace = false;  // counter-clockwise seen from the ray origin
  bool hit() const { return primitive >= 0; }
};

// One ray against one triangle: Woop, Benthin and Wald 2013, "Watertight ray/triangle intersection",
// in double, so rays never slip between triangles that share an edge (a ray exactly on the edge hits
// both). Degenerate triangles (zero area seen along the ray) are missed.
struct TriangleHit {
  double t = 0.0;
  double b1 = 0.0, b2 = 0.0;
  bool frontFace = false;
};
std::optional<TriangleHit> intersectTriangle(const glm::dvec3& origin, const glm::dvec3& direction,
                                             const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                                             double tMin, double tMax);

// Built once from a scene (binned SAH); holds a copy of the triangles, so the scene may go away.
class Bvh {
 public:
  explicit Bvh(const Scene& scene);

  // The nearest hit with tMin < t < tMax; ties go to the first triangle met (deterministic).
  BvhHit closestHit(const RayQuery& ray) const;

  size_t triangleCount() const { return tris_.size(); }
  size_t nodeCount() const { return nodes_.size(); }
  int depth() const { return depth_; }

 private:
  struct Node {
    glm::vec3 lo, hi;     // bounds
    uint32_t offset = 0;  // leaf: first triangle; inner: index of the second child (the first is next)
    uint32_t count = 0;   // leaf: triangle count; 0 for an inner node
  };
  struct Tri {
    glm::vec3 p0, p1, p2;
    uint32_t primitive = 0, triangle = 0;
    bool cullable = false;  // the material is single-sided
  };
  struct BuildItem;

  uint32_t build(std::vector<BuildItem>& items, uint32_t begin, uint32_t end, int depth);

  std::vector<Node> nodes_;
  std::vector<Tri> tris_;
  int depth_ = 0;
};

}  // namespace diffenv
