// bvh_test.cpp — the BVH against brute force, on the sphere scene, at shared edges and vertices, and culling.
#include "renderer/cpu/bvh.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace diffenv {
namespace {

glm::dvec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    glm::dvec3 v(g(rng), g(rng), g(rng));
    double l = glm::length(v);
    if (l > 1e-6) return v / l;
  }
}

glm::dvec3 pos(const Primitive& p, int tri, int k) { return glm::dvec3(p.vertices[p.indices[3 * tri + k]].position); }

// Random triangles of many sizes in [-1, 1]^3, spread over primitives of single- and double-sided materials.
Scene randomScene(std::mt19937& rng, int count) {
  Scene s;
  s.materials = {Material{.doubleSided = false}, Material{.doubleSided = true}};
  std::uniform_real_distribution<float> u(-1.0f, 1.0f), size(0.001f, 0.4f);
  for (int p = 0; p < 4; ++p) {
    Primitive prim;
    prim.material = p % 3 == 2 ? -1 : p % 2;  // -1: the default material, single-sided
    for (int i = 0; i < count / 4; ++i) {
      glm::vec3 c(u(rng), u(rng), u(rng));
      float r = size(rng);
      for (int k = 0; k < 3; ++k) {
        Vertex v{c + r * glm::vec3(u(rng), u(rng), u(rng)), glm::vec3(0, 0, 1), glm::vec2(0)};
        prim.indices.push_back(uint32_t(prim.vertices.size()));
        prim.vertices.push_back(v);
      }
    }
    s.primitives.push_back(std::move(prim));
  }
  updateBounds(s);
  return s;
}

BvhHit bruteForce(const Scene& s, const RayQuery& q) {
  BvhHit best;
  double tBest = q.tMax;
  for (size_t p = 0; p < s.primitives.size(); ++p) {
    const Primitive& prim = s.primitives[p];
    bool cullable = !(prim.material >= 0 && s.materials[prim.material].doubleSided);
    for (size_t t = 0; t < prim.indices.size() / 3; ++t) {
      auto h = intersectTriangle(q.origin, q.direction, pos(prim, int(t), 0), pos(prim, int(t), 1),
                                 pos(prim, int(t), 2), q.tMin, tBest);
      if (!h || (q.cullSingleSidedBackFaces && cullable && !h->frontFace)) continue;
      tBest = h->t;
      best = BvhHit{int(p), int(t), h->t, h->b1, h->b2, h->frontFace};
    }
  }
  return best;
}

TEST(Bvh, TriangleHitGeometry) {
  std::mt19937 rng(1);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    glm::dvec3 p0 = randomUnit(rng), p1 = randomUnit(rng), p2 = randomUnit(rng);
    glm::dvec3 o = 3.0 * randomUnit(rng), target = (p0 + p1 + p2) / 3.0 + 0.3 * randomUnit(rng);
    glm::dvec3 d = target - o;
    auto h = intersectTriangle(o, d, p0, p1, p2, 0.0, 1e30);
    if (!h) continue;
    ++hits;
    glm::dvec3 onTri = (1.0 - h->b1 - h->b2) * p0 + h->b1 * p1 + h->b2 * p2;
    EXPECT_NEAR(glm::length(o + h->t * d - onTri), 0.0, 1e-11);
    EXPECT_GE(h->b1, 0.0);
    EXPECT_GE(h->b2, 0.0);
    EXPECT_LE(h->b1 + h->b2, 1.0 + 1e-15);
    EXPECT_EQ(h->frontFace, glm::dot(glm::cross(p1 - p0, p2 - p0), d) < 0.0);  // CCW seen from the origin
  }
  EXPECT_GT(hits, 5000);
  // Counter-clockwise in the xy plane seen from +z is a front face; the reverse winding is not.
  glm::dvec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), o(0.2, 0.2, 1), d(0, 0, -1);
  EXPECT_TRUE(intersectTriangle(o, d, a, b, c, 0, 10)->frontFace);
  EXPECT_FALSE(intersectTriangle(o, d, a, c, b, 0, 10)->frontFace);
  EXPECT_FALSE(intersectTriangle(o, d, a, b, c, 0, 0.5));                 // beyond tMax
  EXPECT_FALSE(intersectTriangle(o, d, a, b, a * 0.5 + b * 0.5, 0, 10));  // degenerate
}

TEST(Bvh, MatchesBruteForce) {
  std::mt19937 rng(2);
  Scene s = randomScene(rng, 4000);
  Bvh bvh(s);
  EXPECT_EQ(bvh.triangleCount(), 4000u);
  EXPECT_LT(bvh.depth(), 64);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    RayQuery q;
    q.origin = glm::dvec3(u(rng), u(rng), u(rng));
    q.direction = randomUnit(rng) * (i % 3 + 0.5);
    if (i % 7 == 0) q.direction[i % 3] = 0.0;  // axis-parallel planes
    q.tMin = i % 5 == 0 ? 0.3 : 0.0;
    q.tMax = i % 4 == 0 ? 1.0 : 1e30;
    q.cullSingleSidedBackFaces = i % 2 == 0;
    BvhHit a = bvh.closestHit(q), b = bruteForce(s, q);
    ASSERT_EQ(a.hit(), b.hit()) << i;
    if (!a.hit()) continue;
    ++hits;
    EXPECT_EQ(a.t, b.t) << i;
    if (a.t == b.t && (a.primitive != b.primitive || a.triangle != b.triangle)) continue;  // an exact tie
    EXPECT_EQ(a.primitive, b.primitive) << i;
    EXPECT_EQ(a.triangle, b.triangle) << i;
    EXPECT_EQ(a.b1, b.b1);
    EXPECT_EQ(a.frontFace, b.frontFace);
  }
  EXPECT_GT(hits, 5000);
}

TEST(Bvh, SphereScene) {
  Scene s = makeSphereScene();
  Bvh bvh(s);
  std::mt19937 rng(3);
  for (int i = 0; i < 20000; ++i) {
    glm::dvec3 o = 3.0 * randomUnit(rng), target = 0.9 * randomUnit(rng) * std::cbrt(double(i % 97) / 97.0);
    RayQuery q{o, glm::normalize(target - o)};
    BvhHit h = bvh.closestHit(q);
    ASSERT_TRUE(h.hit()) << i;
    EXPECT_TRUE(h.frontFace);
    // The analytic unit sphere, to the tessellation's sagitta (128 x 64 segments: < 1.3e-3).
    double bq = glm::dot(o, q.direction), exact = -bq - std::sqrt(bq * bq - glm::dot(o, o) + 1.0);
    EXPECT_NEAR(h.t, exact, 2e-3);
    const Primitive& prim = s.primitives[h.primitive];
    glm::dvec3 n(0.0);
    double w[3] = {1.0 - h.b1 - h.b2, h.b1, h.b2};
    for (int k = 0; k < 3; ++k) n += w[k] * glm::dvec3(prim.vertices[prim.indices[3 * h.triangle + k]].normal);
    EXPECT_NEAR(glm::length(glm::normalize(n) - glm::normalize(o + h.t * q.direction)), 0.0, 2e-3);
  }
  // From inside every face is a back face: culled (single-sided material), or hit when not culling.
  for (int i = 0; i < 2000; ++i) {
    RayQuery q{glm::dvec3(0.1, -0.2, 0.3), randomUnit(rng)};
    EXPECT_FALSE(bvh.closestHit(q).hit());
    q.cullSingleSidedBackFaces = false;
    BvhHit h = bvh.closestHit(q);
    ASSERT_TRUE(h.hit());
    EXPECT_FALSE(h.frontFace);
  }
}

TEST(Bvh, WatertightAtSharedEdgesAndVertices) {
  // A jittered 32 x 32 grid of convex quads (shared vertices, non-dyadic coordinates), planar and
  // tilted in space, so it has no folds: rays aimed exactly at every interior vertex and at points of
  // every interior edge, from many origins, must all hit.
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> jitter(-0.2f, 0.2f);
  Scene s;
  Primitive prim;
  const int n = 32;
  glm::mat3 rot(glm::dvec3(0.8, 0.36, 0.48), glm::dvec3(-0.6, 0.48, 0.64), glm::dvec3(0.0, -0.8, 0.6));
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      glm::vec3 p(i + (i % n ? jitter(rng) : 0.0f), j + (j % n ? jitter(rng) : 0.0f), 0.0f);
      prim.vertices.push_back(Vertex{rot * (p / float(n) - 0.5f), glm::vec3(0, 0, 1), glm::vec2(0)});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      prim.indices.insert(prim.indices.end(), {a, b, d, a, d, c});
    }
  s.primitives.push_back(prim);
  updateBounds(s);
  Bvh bvh(s);
  auto vtx = [&](int i, int j) { return glm::dvec3(prim.vertices[j * (n + 1) + i].position); };
  std::uniform_real_distribution<double> along(0.0, 1.0);
  int rays = 0, misses = 0;
  auto shoot = [&](glm::dvec3 o, glm::dvec3 target) {
    RayQuery q{o, target - o};
    q.cullSingleSidedBackFaces = false;
    ++rays;
    misses += !bvh.closestHit(q).hit();
  };
  for (int k = 0; k < 20; ++k) {
    glm::dvec3 o = 2.5 * randomUnit(rng);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        if (i > 0 && j > 0) shoot(o, vtx(i, j));  // interior vertex: up to six triangles meet
        // Interior edges: the quad's diagonal, its bottom edge (j > 0) and its left edge (i > 0).
        shoot(o, glm::mix(vtx(i, j), vtx(i + 1, j + 1), along(rng)));
        if (j > 0) shoot(o, glm::mix(vtx(i, j), vtx(i + 1, j), along(rng)));
        if (i > 0) shoot(o, glm::mix(vtx(i, j), vtx(i, j + 1), 0.5));
      }
  }
  EXPECT_GT(rays, 50000);
  EXPECT_EQ(misses, 0);
}

TEST(Bvh, CullsSingleSidedBackFacesOnly) {
  // Two unit quads facing +z at z = 0 and z = -1; a ray from below (+z direction) sees their backs.
  auto quad = [](float z, int material) {
    Primitive p;
    for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)})
      p.vertices.push_back(Vertex{glm::vec3(c, z), glm::vec3(0, 0, 1), glm::vec2(0)});
    p.indices = {0, 1, 2, 0, 2, 3};
    p.material = material;
    return p;
  };
  Scene s;
  s.materials = {Material{.doubleSided = false}, Material{.doubleSided = true}};
  s.primitives = {quad(0.0f, 0), quad(-1.0f, 1)};
  updateBounds(s);
  Bvh bvh(s);
  RayQuery down{glm::dvec3(0.1, 0.2, 5), glm::dvec3(0, 0, -1)};
  BvhHit h = bvh.closestHit(down);
  EXPECT_EQ(h.primitive, 0);
  EXPECT_TRUE(h.frontFace);
  EXPECT_DOUBLE_EQ(h.t, 5.0);
  RayQuery up{glm::dvec3(0.1, 0.2, -5), glm::dvec3(0, 0, 1)};
  h = bvh.closestHit(up);
  EXPECT_EQ(h.primitive, 1);  // double-sided: its back face is hit
  EXPECT_FALSE(h.frontFace);
  up.origin.z = -0.5;  // above the double-sided quad: the single-sided back face is transparent
  EXPECT_FALSE(bvh.closestHit(up).hit());
  up.cullSingleSidedBackFaces = false;
  EXPECT_EQ(bvh.closestHit(up).primitive, 0);
  down.tMin = 5.5;  // past the first quad: the second
  EXPECT_EQ(bvh.closestHit(down).primitive, 1);
  down.tMax = 5.9;  // and before the second: nothing
  EXPECT_FALSE(bvh.closestHit(down).hit());
}

TEST(Bvh, EmptyAndDegenerateInput) {
  Scene empty;
  Bvh none(empty);
  EXPECT_FALSE(none.closestHit(RayQuery{}).hit());
  // 5000 copies of one triangle (all centroids equal) and a zero-area one: bounded depth, still hit.
  Scene s;
  Primitive p;
  p.vertices = {Vertex{{0, 0, 0}, {0, 0, 1}, {0, 0}}, Vertex{{1, 0, 0}, {0, 0, 1}, {0, 0}},
                Vertex{{0, 1, 0}, {0, 0, 1}, {0, 0}}, Vertex{{2, 2, 0}, {0, 0, 1}, {0, 0}}};
  for (int i = 0; i < 5000; ++i) p.indices.insert(p.indices.end(), {0, 1, 2});
  p.indices.insert(p.indices.end(), {0, 3, 3});
  s.primitives.push_back(p);
  updateBounds(s);
  Bvh bvh(s);
  EXPECT_LT(bvh.depth(), 20);
  BvhHit h = bvh.closestHit(RayQuery{glm::dvec3(0.2, 0.2, 1), glm::dvec3(0, 0, -1)});
  EXPECT_TRUE(h.hit());
  EXPECT_NEAR(h.b1, 0.2, 1e-12);
  EXPECT_NEAR(h.b2, 0.2, 1e-12);
  EXPECT_FALSE(bvh.closestHit(RayQuery{glm::dvec3(1.0, 1.0, 1), glm::dvec3(0, 0, -1)}).hit());
}

}  // namespace
}  // namespace diffenv
