// raster.cpp — triangles to pixel centres as the device does it: float clip space, depth clipping, snapping, top-left.
#include "renderer/cpu/raster.h"

#include <algorithm>
#include <cmath>

namespace diffenv {

namespace {

using Int = __int128;  // edge functions of snapped coordinates: products of two 40-bit differences

// One vertex after the vertex shader: clip-space position, float, as scene.vert's
// `frame.viewProj * vec4(inPosition, 1.0)` computes it (GLSL's matrix times vector: column by column).
glm::vec4 clipPosition(const glm::mat4& m, const glm::vec3& p) { return m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3]; }

// Signed distances to the two depth planes of Vulkan's clip volume, 0 <= z <= w (the device clips
// there; x and y are left to the guard band and the scissor, as on lavapipe).
float planeDistance(const glm::vec4& c, int plane) { return plane == 0 ? c.z : c.w - c.z; }

// Sutherland-Hodgman against both depth planes in float, in the manner of Mesa's draw clipper: the
// polygon keeps the order of its input, and a new vertex is interpolated from the outside vertex towards
// the inside one (so the two triangles of a shared edge make the same vertex). Returns the vertex count.
int clipToDepthRange(const glm::vec4 in[3], glm::vec4 out[8]) {
  glm::vec4 a[8], b[8];
  int n = 3;
  std::copy(in, in + 3, a);
  glm::vec4* list = a;
  glm::vec4* next = b;
  for (int plane = 0; plane < 2; ++plane) {
    bool anyOut = false;
    for (int i = 0; i < n; ++i) anyOut |= planeDistance(list[i], plane) < 0.0f;
    if (!anyOut) continue;
    int m = 0;
    glm::vec4 prev = list[0];
    float dPrev = planeDistance(prev, plane);
    for (int i = 1; i <= n; ++i) {
      const glm::vec4 v = list[i % n];
      const float d = planeDistance(v, plane);
      if (!(dPrev < 0.0f)) next[m++] = prev;
      if (d * dPrev <= 0.0f && d - dPrev != 0.0f) {  // Mesa's DIFFERENT_SIGNS
        if (d < 0.0f) {                              // leaving: from v (outside) towards prev
          const float t = d / (d - dPrev);
          next[m++] = v + t * (prev - v);
        } else {  // coming back: from prev (outside) towards v
          const float t = dPrev / (dPrev - d);
          next[m++] = prev + t * (v - prev);
        }
      }
      prev = v;
      dPrev = d;
      if (m >= 7) break;  // a triangle against two planes has at most 5 vertices
    }
    n = m;
    std::swap(list, next);
    if (n < 3) return 0;
  }
  std::copy(list, list + n, out);
  return n;
}

struct Window {
  float x, y, z;  // window coordinates (pixels, y down; depth 0..1)
};

struct Setup {
  const RasterGrid& grid;
  int bits;
  float one;  // 2^bits
  std::vector<RasterHit>& hits;

  // Viewport transform in float, as the device does it: x / w * (W / 2) + W / 2 (viewport at 0, 0; depth 0..1).
  Window window(const glm::vec4& c) const {
    const float oow = 1.0f / c.w;
    const float sx = 0.5f * float(grid.targetWidth), sy = 0.5f * float(grid.targetHeight);
    return {c.x * oow * sx + sx, c.y * oow * sy + sy, c.z * oow};
  }
  // A window coordinate on the sub-pixel grid, relative to the pixel centres (x - 1/2), rounded to
  // nearest even as lavapipe's _mm_cvtps_epi32 does.
  int64_t snap(float v) const {
    const float s = std::nearbyint((v - 0.5f) * one);
    return std::abs(s) < 9.0e18f ? int64_t(s) : (s < 0.0f ? INT64_MIN / 4 : INT64_MAX / 4);
  }

  void triangle(const Window w[3], int primitive, int triangle, bool cullBack) {
    int64_t X[3], Y[3];
    for (int i = 0; i < 3; ++i) {
      if (!(std::isfinite(w[i].x) && std::isfinite(w[i].y) && std::isfinite(w[i].z))) return;
      X[i] = snap(w[i].x);
      Y[i] = snap(w[i].y);
    }
    Int area = Int(X[1] - X[0]) * Int(Y[2] - Y[0]) - Int(X[2] - X[0]) * Int(Y[1] - Y[0]);
    if (area == 0) return;  // degenerate on the sub-pixel grid: no fragments
    // With y down, a counter-clockwise triangle on screen has a negative cross product here.
    const bool front = area < 0;
    if (cullBack && !front) return;
    int o[3] = {0, 1, 2};
    if (area < 0) std::swap(o[1], o[2]), area = -area;  // now every edge has the inside on its positive side
    // Edge e runs from vertex o[e] to o[e + 1]: E(p) = dx (py - ay) - dy (px - ax) > 0 inside. The top-left
    // rule keeps samples exactly on an edge when it is a top edge (horizontal, inside below: dx > 0) or a
    // left edge (inside to its right with y down: dy < 0).
    int64_t ax[3], ay[3], dx[3], dy[3];
    bool topLeft[3];
    for (int e = 0; e < 3; ++e) {
      const int i = o[e], j = o[(e + 1) % 3];
      ax[e] = X[i], ay[e] = Y[i];
      dx[e] = X[j] - X[i], dy[e] = Y[j] - Y[i];
      topLeft[e] = dy[e] < 0 || (dy[e] == 0 && dx[e] > 0);
    }
    // The samples inside the snapped bounding box: target pixel p has sub-pixel coordinate p * 2^bits.
    const int64_t loX = std::min({X[0], X[1], X[2]}), hiX = std::max({X[0], X[1], X[2]});
    const int64_t loY = std::min({Y[0], Y[1], Y[2]}), hiY = std::max({Y[0], Y[1], Y[2]});
    auto firstSample = [&](int64_t lo, int count) {   // smallest i with (k i + offset) 2^bits >= lo
      const double px = std::ceil(double(lo) / one);  // target pixel
      const double i = std::ceil((px - grid.offset) / grid.k);
      return int(std::clamp(i, 0.0, double(count)));
    };
    auto lastSample = [&](int64_t hi, int count) {  // largest i with (k i + offset) 2^bits <= hi, + 1
      const double px = std::floor(double(hi) / one);
      const double i = std::floor((px - grid.offset) / grid.k);
      return int(std::clamp(i + 1.0, 0.0, double(count)));
    };
    const int i0 = firstSample(loX, grid.width), i1 = lastSample(hiX, grid.width);
    const int j0 = firstSample(loY, grid.height), j1 = lastSample(hiY, grid.height);
    if (i0 >= i1 || j0 >= j1) return;
    // Depth: window z interpolated linearly on screen from the vertices' window positions (unsnapped).
    const double ex1 = double(w[1].x) - w[0].x, ey1 = double(w[1].y) - w[0].y;
    const double ex2 = double(w[2].x) - w[0].x, ey2 = double(w[2].y) - w[0].y;
    const double det = ex1 * ey2 - ex2 * ey1;
    const double dz1 = double(w[1].z) - w[0].z, dz2 = double(w[2].z) - w[0].z;
    for (int j = j0; j < j1; ++j) {
      const int py = grid.k * j + grid.offset;
      const int64_t sy = int64_t(py) << bits;
      for (int i = i0; i < i1; ++i) {
        const int px = grid.k * i + grid.offset;
        const int64_t sx = int64_t(px) << bits;
        bool inside = true;
        for (int e = 0; e < 3 && inside; ++e) {
          const Int E = Int(dx[e]) * Int(sy - ay[e]) - Int(dy[e]) * Int(sx - ax[e]);
          inside = E > 0 || (E == 0 && topLeft[e]);
        }
        if (!inside) continue;
        double z = w[0].z;
        if (det != 0.0) {
          const double qx = px + 0.5 - w[0].x, qy = py + 0.5 - w[0].y;
          const double b1 = (qx * ey2 - ex2 * qy) / det, b2 = (ex1 * qy - qx * ey1) / det;
          z += b1 * dz1 + b2 * dz2;
        }
        const float depth = float(std::clamp(z, 0.0, 1.0));
        RasterHit& h = hits[size_t(j) * grid.width + i];
        if (!(depth < h.depth)) continue;  // VK_COMPARE_OP_LESS against the cleared 1.0 and earlier draws
        h = RasterHit{primitive, triangle, front, depth};
      }
    }
  }
};

}  // namespace

std::vector<RasterHit> rasterizeScene(const Scene& scene, const glm::mat4& viewProj, const RasterGrid& grid,
                                      int subPixelBits) {
  std::vector<RasterHit> hits(size_t(std::max(0, grid.width)) * size_t(std::max(0, grid.height)));
  if (hits.empty() || grid.targetWidth <= 0 || grid.targetHeight <= 0 || grid.k < 1) return hits;
  const int bits = std::clamp(subPixelBits, 0, 16);
  Setup setup{grid, bits, float(1 << bits), hits};
  std::vector<glm::vec4> clip;
  for (size_t pi = 0; pi < scene.primitives.size(); ++pi) {
    const Primitive& prim = scene.primitives[pi];
    const bool doubleSided =
        prim.material >= 0 && prim.material < int(scene.materials.size()) && scene.materials[prim.material].doubleSided;
    clip.resize(prim.vertices.size());
    for (size_t v = 0; v < prim.vertices.size(); ++v) clip[v] = clipPosition(viewProj, prim.vertices[v].position);
    for (size_t k = 0; k + 2 < prim.indices.size(); k += 3) {
      const uint32_t idx[3] = {prim.indices[k], prim.indices[k + 1], prim.indices[k + 2]};
      if (idx[0] >= clip.size() || idx[1] >= clip.size() || idx[2] >= clip.size()) continue;
      const glm::vec4 c[3] = {clip[idx[0]], clip[idx[1]], clip[idx[2]]};
      const int tri = int(k / 3);
      bool inside = true;
      for (int plane = 0; plane < 2; ++plane)
        for (const glm::vec4& v : c) inside = inside && planeDistance(v, plane) >= 0.0f;
      if (inside) {
        const Window w[3] = {setup.window(c[0]), setup.window(c[1]), setup.window(c[2])};
        setup.triangle(w, int(pi), tri, !doubleSided);
        continue;
      }
      // Crossing a depth plane: the clipped polygon as a fan, each triangle culled and snapped on its own.
      glm::vec4 poly[8];
      const int n = clipToDepthRange(c, poly);
      for (int i = 2; i < n; ++i) {
        const Window w[3] = {setup.window(poly[0]), setup.window(poly[i - 1]), setup.window(poly[i])};
        setup.triangle(w, int(pi), tri, !doubleSided);
      }
    }
  }
  return hits;
}

}  // namespace diffenv
