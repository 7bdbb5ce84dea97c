// bvh.cpp — binned-SAH BVH build and stack traversal with watertight double-precision triangle tests.
#include "renderer/cpu/bvh.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace diffenv {

namespace {

constexpr int kBins = 16;
constexpr uint32_t kMaxLeaf = 4;   // a node with more triangles is always split
constexpr int kMaxSahDepth = 48;   // below this depth splits are by median: depth stays bounded
constexpr int kStackSize = 128;    // > kMaxSahDepth + log2(max triangles) + 1
constexpr double kBoxPad = 1e-12;  // relative widening of slab distances against rounding (cf. Ize 2013)

struct Box {
  glm::vec3 lo{1e30f}, hi{-1e30f};
  void add(glm::vec3 p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  void add(const Box& b) {
    lo = glm::min(lo, b.lo);
    hi = glm::max(hi, b.hi);
  }
  double area() const {
    if (lo.x > hi.x) return 0.0;
    glm::dvec3 e = glm::dvec3(hi) - glm::dvec3(lo);
    return 2.0 * (e.x * e.y + e.y * e.z + e.z * e.x);
  }
};

}  // namespace

std::optional<TriangleHit> intersectTriangle(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& p0,
                                             const glm::dvec3& p1, const glm::dvec3& p2, double tMin, double tMax) {
  // Permute so that z is the dominant direction axis; swap x, y to keep the winding when d.z < 0.
  int kz = 0;
  if (std::abs(d.y) > std::abs(d[kz])) kz = 1;
  if (std::abs(d.z) > std::abs(d[kz])) kz = 2;
  if (d[kz] == 0.0) return std::nullopt;  // zero (or NaN) direction
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  if (d[kz] < 0.0) std::swap(kx, ky);
  const double sx = d[kx] / d[kz], sy = d[ky] / d[kz], sz = 1.0 / d[kz];
  const glm::dvec3 a = p0 - o, b = p1 - o, c = p2 - o;
  // Shear each vertex once: a vertex shared by two triangles gets the same 2D position in both.
  const double ax = a[kx] - sx * a[kz], ay = a[ky] - sy * a[kz];
  const double bx = b[kx] - sx * b[kz], by = b[ky] - sy * b[kz];
  const double cx = c[kx] - sx * c[kz], cy = c[ky] - sy * c[kz];
  // Edge functions: an edge gives exactly the negated value in the neighbour that shares it, and zero
  // counts as inside for both, so no ray passes between them (Woop, Benthin, Wald 2013). In double,
  // the float paper's extended-precision retry for exact zeros is not needed for that guarantee.
  const double u = cx * by - cy * bx, v = ax * cy - ay * cx, w = bx * ay - by * ax;
  if ((u < 0 || v < 0 || w < 0) && (u > 0 || v > 0 || w > 0)) return std::nullopt;
  const double det = u + v + w;
  if (det == 0.0 || !std::isfinite(det)) return std::nullopt;
  const double tScaled = u * (sz * a[kz]) + v * (sz * b[kz]) + w * (sz * c[kz]);
  const double t = tScaled / det;
  if (!(t > tMin && t < tMax)) return std::nullopt;
  TriangleHit hit;
  hit.t = t;
  hit.b1 = v / det;
  hit.b2 = w / det;
  hit.frontFace = det > 0.0;  // counter-clockwise seen from the origin: (p1-p0)x(p2-p0) . d < 0
  return hit;
}

struct Bvh::BuildItem {
  Box box;
  glm::vec3 centroid;
  uint32_t tri = 0;
};

Bvh::Bvh(const Scene& scene) {
  std::vector<BuildItem> items;
  for (size_t pi = 0; pi < scene.primitives.size(); ++pi) {
    const Primitive& prim = scene.primitives[pi];
    bool doubleSided =
        prim.material >= 0 && prim.material < int(scene.materials.size()) && scene.materials[prim.material].doubleSided;
    for (size_t k = 0; k + 2 < prim.indices.size(); k += 3) {
      uint32_t i0 = prim.indices[k], i1 = prim.indices[k + 1], i2 = prim.indices[k + 2];
      if (i0 >= prim.vertices.size() || i1 >= prim.vertices.size() || i2 >= prim.vertices.size()) continue;
      Tri tri{prim.vertices[i0].position,
              prim.vertices[i1].position,
              prim.vertices[i2].position,
              uint32_t(pi),
              uint32_t(k / 3),
              !doubleSided};
      bool finite = true;
      for (int c = 0; c < 3; ++c)
        finite = finite && std::isfinite(tri.p0[c]) && std::isfinite(tri.p1[c]) && std::isfinite(tri.p2[c]);
      if (!finite) continue;
      BuildItem item;
      item.box.add(tri.p0);
      item.box.add(tri.p1);
      item.box.add(tri.p2);
      item.centroid = 0.5f * (item.box.lo + item.box.hi);
      item.tri = uint32_t(tris_.size());
      tris_.push_back(tri);
      items.push_back(item);
    }
  }
  if (items.empty()) return;
  nodes_.reserve(2 * items.size() / kMaxLeaf + 1);
  build(items, 0, uint32_t(items.size()), 1);
  std::vector<Tri> ordered;
  ordered.reserve(tris_.size());
  for (const BuildItem& it : items) ordered.push_back(tris_[it.tri]);
  tris_ = std::move(ordered);
}

uint32_t Bvh::build(std::vector<BuildItem>& items, uint32_t begin, uint32_t end, int depth) {
  depth_ = std::max(depth_, depth);
  const uint32_t index = uint32_t(nodes_.size());
  nodes_.push_back(Node{});
  Box box, cbox;
  for (uint32_t i = begin; i < end; ++i) {
    box.add(items[i].box);
    cbox.add(items[i].centroid);
  }
  nodes_[index].lo = box.lo;
  nodes_[index].hi = box.hi;
  const uint32_t n = end - begin;
  auto makeLeaf = [&] {
    nodes_[index].offset = begin;
    nodes_[index].count = n;
    return index;
  };
  if (n <= 1) return makeLeaf();
  const glm::vec3 extent = cbox.hi - cbox.lo;
  auto binOf = [&](const BuildItem& it, int ax) {
    return std::min(kBins - 1, int((double(it.centroid[ax]) - cbox.lo[ax]) * (kBins / double(extent[ax]))));
  };
  // Binned SAH over the three axes: cost 1 per node visit and per triangle test; a leaf costs n.
  double bestCost = double(n);
  int bestAxis = -1, bestBin = -1;
  for (int ax = 0; ax < 3 && depth < kMaxSahDepth; ++ax) {
    if (!(extent[ax] > 0.0f)) continue;
    std::array<Box, kBins> bins;
    std::array<uint32_t, kBins> counts{};
    for (uint32_t i = begin; i < end; ++i) {
      int b = binOf(items[i], ax);
      bins[b].add(items[i].box);
      counts[b]++;
    }
    std::array<double, kBins> rightArea{};
    std::array<uint32_t, kBins> rightCount{};
    Box acc;
    uint32_t cnt = 0;
    for (int b = kBins - 1; b > 0; --b) {
      acc.add(bins[b]);
      cnt += counts[b];
      rightArea[b] = acc.area();
      rightCount[b] = cnt;
    }
    acc = Box{};
    cnt = 0;
    for (int b = 0; b < kBins - 1; ++b) {
      acc.add(bins[b]);
      cnt += counts[b];
      if (cnt == 0 || rightCount[b + 1] == 0) continue;
      double cost = 1.0 + (acc.area() * cnt + rightArea[b + 1] * rightCount[b + 1]) / std::max(box.area(), 1e-300);
      if (cost < bestCost) {
        bestCost = cost;
        bestAxis = ax;
        bestBin = b;
      }
    }
  }
  uint32_t mid = end;
  if (bestAxis >= 0) {
    auto it = std::partition(items.begin() + begin, items.begin() + end,
                             [&](const BuildItem& x) { return binOf(x, bestAxis) <= bestBin; });
    mid = uint32_t(it - items.begin());
  } else if (n <= kMaxLeaf) {
    return makeLeaf();
  }
  if (mid <= begin || mid >= end) {
    // No useful SAH split: median along the widest centroid axis (by list position if all coincide).
    int axis = extent.y > extent.x ? 1 : 0;
    if (extent.z > extent[axis]) axis = 2;
    mid = begin + n / 2;
    std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                     [axis](const BuildItem& a, const BuildItem& b) { return a.centroid[axis] < b.centroid[axis]; });
  }
  build(items, begin, mid, depth + 1);
  const uint32_t right = build(items, mid, end, depth + 1);
  nodes_[index].offset = right;
  nodes_[index].count = 0;
  return index;
}

BvhHit Bvh::closestHit(const RayQuery& ray) const {
  BvhHit best;
  if (nodes_.empty()) return best;
  const glm::dvec3 o = ray.origin, d = ray.direction;
  glm::dvec3 inv;
  for (int c = 0; c < 3; ++c) inv[c] = 1.0 / (d[c] != 0.0 ? d[c] : std::copysign(1e-200, d[c]));  // finite: no 0 * inf
  double tBest = ray.tMax;
  // Slab test: the entry distance of the node's box, or +inf when the ray misses it before tBest.
  constexpr double kMiss = std::numeric_limits<double>::infinity();
  auto enter = [&](const Node& nd) {
    double t0 = ray.tMin, t1 = tBest;
    for (int c = 0; c < 3; ++c) {
      double tn = (double(nd.lo[c]) - o[c]) * inv[c], tf = (double(nd.hi[c]) - o[c]) * inv[c];
      if (tn > tf) std::swap(tn, tf);
      t0 = std::max(t0, tn - std::abs(tn) * kBoxPad);
      t1 = std::min(t1, tf + std::abs(tf) * kBoxPad);
    }
    return t0 <= t1 ? t0 : kMiss;
  };
  if (enter(nodes_[0]) == kMiss) return best;
  uint32_t stack[kStackSize];
  int sp = 0;
  uint32_t idx = 0;
  for (;;) {
    const Node& nd = nodes_[idx];
    if (nd.count > 0) {
      for (uint32_t i = nd.offset; i < nd.offset + nd.count; ++i) {
        const Tri& tri = tris_[i];
        auto h = intersectTriangle(o, d, glm::dvec3(tri.p0), glm::dvec3(tri.p1), glm::dvec3(tri.p2), ray.tMin, tBest);
        if (!h || (ray.cullSingleSidedBackFaces && tri.cullable && !h->frontFace)) continue;
        tBest = h->t;
        best = BvhHit{int(tri.primitive), int(tri.triangle), h->t, h->b1, h->b2, h->frontFace};
      }
    } else {
      uint32_t a = idx + 1, b = nd.offset;
      double ta = enter(nodes_[a]), tb = enter(nodes_[b]);
      if (tb < ta) {
        std::swap(a, b);
        std::swap(ta, tb);
      }
      if (ta != kMiss) {
        if (tb != kMiss) stack[sp++] = b;
        idx = a;
        continue;
      }
    }
    if (sp == 0) break;
    idx = stack[--sp];
  }
  return best;
}

}  // namespace diffenv
