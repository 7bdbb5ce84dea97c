// reference.cpp — the CPU ground truth: ray-traced hits, the shader's roughness, the kernel's expectation by quadrature.
#include "renderer/cpu/reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "renderer/core/parallel.h"
#include "renderer/core/shading.h"
#include "renderer/cpu/fast_atan.h"
#include "renderer/cpu/raster.h"

namespace diffenv {

namespace sh = shading;

namespace {

// ---- lat-long coordinates: dirToLatLong of kernel.glsl, two directions at a time (agrees to ~4e-16) ----

typedef double D2 __attribute__((vector_size(16)));     // GCC/Clang vector extensions: SSE2 on x86-64
typedef long long M2 __attribute__((vector_size(16)));  // lane masks (all ones / zero) of comparisons

inline D2 splat(double x) { return D2{x, x}; }
inline D2 ma(D2 a, D2 b, D2 c) { return a * b + c; }
inline D2 sqrt2(D2 x) {
#if defined(__SSE2__)
  return _mm_sqrt_pd(x);
#else
  return D2{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}

// atan2 per lane by fast_atan.h's table, branch-free: one division (z = min/max, or (min - max)/(min + max) past tan(pi/8), then
// + pi/4), Estrin's scheme for the polynomial, octant and sign fixes as std::atan2 (signed zeros too).
inline __attribute__((always_inline)) D2 atan2x2(D2 y, D2 x) {
  const M2 signBit = (M2)splat(-0.0);
  const D2 ax = (D2)((M2)x & ~signBit), ay = (D2)((M2)y & ~signBit);
  const M2 yBigger = ay > ax;
  const D2 mx = yBigger ? ay : ax, mn = yBigger ? ax : ay;
  const M2 big = mn > splat(kTanPi8) * mx;
  const D2 num = big ? mn - mx : mn;
  D2 den = big ? mn + mx : mx;
  den = den > splat(0.0) ? den : splat(1.0);
  const D2 z = num / den, s = z * z, s2 = s * s, s4 = s2 * s2, s8 = s4 * s4;
  auto c = [](int k) { return splat(kAtanPoly[k]); };
  const D2 q0 = ma(c(1), s, c(0)), q1 = ma(c(3), s, c(2)), q2 = ma(c(5), s, c(4)), q3 = ma(c(7), s, c(6));
  const D2 q4 = ma(c(9), s, c(8)), q5 = ma(c(11), s, c(10)), q6 = ma(c(13), s, c(12));
  const D2 poly = ma(ma(q6, s4, ma(q5, s2, q4)), s8, ma(ma(q3, s2, q2), s4, ma(q1, s2, q0)));
  D2 a = z * poly + (big ? splat(0.25 * DE_PI) : splat(0.0));
  a = yBigger ? splat(0.5 * DE_PI) - a : a;
  a = ((M2)x & signBit) != 0 ? splat(DE_PI) - a : a;
  return (D2)((M2)a | ((M2)y & signBit));
}

// dirToLatLong for two directions: u = atan(x, -z)/(2 pi) + 1/2 (1/2 at the poles), v = atan(rxz, y)/pi.
inline __attribute__((always_inline)) void latLong2(D2 x, D2 y, D2 z, D2& u, D2& v) {
  const D2 rxz = sqrt2(x * x + z * z);
  u = rxz > splat(0.0) ? ma(atan2x2(x, -z), splat(DE_INV_TWO_PI), splat(0.5)) : splat(0.5);
  v = atan2x2(rxz, y) * splat(DE_INV_PI);
}

glm::dvec2 latLong(const glm::dvec3& d) {
  D2 u, v;
  latLong2(splat(d.x), splat(d.y), splat(d.z), u, v);
  return glm::dvec2(u[0], v[0]);
}

// floor for the texel coordinates (no SSE4.1 round instruction on baseline x86-64).
inline long floorToLong(double x) {
  long i = long(x);
  return double(i) > x ? i - 1 : i;
}

// ---- level-0 bilinear lookup: the arithmetic of sampleLevel (renderer/io/env_sampling.cpp), inlined -----------------

struct Level0 {
  const float* texels = nullptr;
  int w = 0, h = 0;
  explicit Level0(const Environment& env) {
    if (env.levels.empty() || env.levels[0].width <= 0 || env.levels[0].height <= 0) return;
    texels = env.levels[0].rgba.data();
    w = env.levels[0].width;
    h = env.levels[0].height;
  }
  bool valid() const { return texels != nullptr; }

  glm::dvec3 operator()(glm::dvec2 uv) const {
    const double x = uv.x * w - 0.5, y = uv.y * h - 0.5;
    if (!(std::abs(x) < 1e15 && std::abs(y) < 1e15)) return glm::dvec3(0.0);  // NaN direction
    const long ix = floorToLong(x), iy = floorToLong(y);
    const double ax = x - double(ix), ay = y - double(iy);
    int x0 = int(ix), x1 = int(ix + 1);
    if (x0 < 0 || x1 >= w) {
      auto wrap = [this](long i) {
        long m = i % w;
        return int(m < 0 ? m + w : m);
      };
      x0 = wrap(ix);
      x1 = wrap(ix + 1);
    }
    const int y0 = int(std::clamp<long>(iy, 0, h - 1)), y1 = int(std::clamp<long>(iy + 1, 0, h - 1));
    const float* r0 = texels + size_t(y0) * w * 4;
    const float* r1 = texels + size_t(y1) * w * 4;
    auto texel = [](const float* row, int tx) {
      const float* p = row + size_t(tx) * 4;
      return glm::dvec3(p[0], p[1], p[2]);
    };
    const glm::dvec3 top = texel(r0, x0) * (1.0 - ax) + texel(r0, x1) * ax;
    const glm::dvec3 bottom = texel(r1, x0) * (1.0 - ax) + texel(r1, x1) * ax;
    return top * (1.0 - ay) + bottom * ay;
  }
  glm::dvec3 lookupUv(glm::dvec2 uv, double maxLum) const {
    const glm::dvec3 c = (*this)(uv);
    return maxLum > 0.0 ? sh::clampLuminance(c, maxLum) : c;
  }
  glm::dvec3 lookup(const glm::dvec3& dir, double maxLum) const { return lookupUv(latLong(dir), maxLum); }
};

// ---- the quadrature of the paper's kernel --------------------------------------------------------------
//
// I = 1/(2 pi A) int_0^A int_0^2pi L(d(a, th)) dth da,  A = t pi/2: midpoint rule in a (rings) and on
// each ring the periodic trapezoid rule in th, the rings' phases staggered by the golden ratio. Spacing
// h = (pi / H0) / samplesPerTexel in both. Near a pole u-texels narrow by sin(polar): there rings get
// samplesPerTexel nodes per texel they cross, and radial bins more rings (docs/reference.md).

constexpr int kMinRings = 16;  // small cones cover few texels, so few kinks: their errors cancel less
constexpr int kMinRingNodes = 32;
constexpr int kProbeNodes = 16;            // coarse pass over a ring near a pole to measure its length in texels
constexpr int kMaxBins = 32;               // radial bins near a pole, each with its own ring count
constexpr int kSpokes = 16;                // coarse radial paths that measure each bin's length in texels
constexpr double kPoleSin = 0.95;          // adapt where sin(polar angle) < this: u-texels 5% narrower and more
constexpr double kMaxRadialRefine = 16.0;  // rings per bin at most this many times the base count

struct Ring {
  double sinA, cosA;
  double weight;  // of the ring's mean in the kernel's expectation (all weights sum to 1)
  int nodes;
  double phase;  // angle of the first node
};

// Length in texels (u across the seam) of the polyline through directions d[0..n-1] (n even).
double texelLength(const Level0& env, const glm::dvec3* d, int n) {
  double len = 0.0, px = 0.0, py = 0.0;
  bool prevPole = false;
  for (int j = 0; j < n; j += 2) {
    D2 u, v;
    latLong2(D2{d[j].x, d[j + 1].x}, D2{d[j].y, d[j + 1].y}, D2{d[j].z, d[j + 1].z}, u, v);
    for (int k = 0; k < 2; ++k) {
      const double x = u[k] * env.w, y = v[k] * env.h;
      const bool pole = v[k] == 0.0 || v[k] == 1.0;  // u is arbitrary there: a path from it crosses no u
      if (j + k > 0) {
        double dx = pole || prevPole ? 0.0 : std::abs(x - px);
        dx = std::min(dx, env.w - dx);
        len += std::sqrt(dx * dx + (y - py) * (y - py));
      }
      px = x, py = y, prevPole = pole;
    }
  }
  return len;
}

// Length of a ring in texels, from kProbeNodes chords.
double ringTexelLength(const Level0& env, const sh::Frame& f, double sinA, double cosA) {
  glm::dvec3 d[kProbeNodes + 2];
  for (int j = 0; j <= kProbeNodes; ++j) d[j] = sh::frameToWorld(f, sinA, cosA, DE_TWO_PI * j / kProbeNodes);
  d[kProbeNodes + 1] = d[kProbeNodes];  // pad to even (a zero-length chord)
  return texelLength(env, d, kProbeNodes + 2);
}

// Rings per radial bin of equal width: base spacing h, and near a pole samplesPerTexel rings per texel
// that a radial path crosses in the bin, as the RMS over kSpokes paths: u-texels are narrow there,
// and the RMS refines a bin in proportion to how much of it lies in the narrow texels.
std::vector<int> ringsPerBin(const Level0& env, const sh::Frame& f, double A, double spt, int nBase, double polar) {
  const double coneToPole = std::max(0.0, std::min(polar, DE_PI - polar) - A);
  if (std::sin(std::min(coneToPole, 0.5 * DE_PI)) >= kPoleSin) return {nBase};
  const int bins = std::min(nBase, kMaxBins);
  std::vector<double> sum2(bins, 0.0);
  std::vector<glm::dvec3> path(bins + 1);
  for (int s = 0; s < kSpokes; ++s) {
    const double th = DE_TWO_PI * (s + 0.5) / kSpokes;
    for (int k = 0; k <= bins; ++k) path[k] = sh::frameToWorld(f, std::sin(A * k / bins), std::cos(A * k / bins), th);
    for (int k = 0; k < bins; ++k) {
      glm::dvec3 seg[2] = {path[k], path[k + 1]};
      const double len = texelLength(env, seg, 2);
      sum2[k] += len * len;
    }
  }
  std::vector<int> counts(bins);
  const double base = std::ceil(double(nBase) / bins);
  for (int k = 0; k < bins; ++k)
    counts[k] = int(std::min(std::max(base, std::ceil(spt * std::sqrt(sum2[k] / kSpokes))), kMaxRadialRefine * base));
  return counts;
}

std::vector<Ring> ringTable(const Level0& env, const sh::Frame& f, double t, double spt) {
  const double A = sh::coneHalfAngle(t);
  const double h = (DE_PI / env.h) / spt;
  const int nBase = std::max(kMinRings, int(std::ceil(A / h - 1e-9)));
  const double polar = std::atan2(std::sqrt(f.b.x * f.b.x + f.b.z * f.b.z), f.b.y);  // axis from +Y
  const std::vector<int> counts = ringsPerBin(env, f, A, spt, nBase, polar);
  const double binWidth = A / counts.size();
  std::vector<Ring> rings;
  for (size_t k = 0; k < counts.size(); ++k)
    for (int m = 0; m < counts[k]; ++m) {
      const double a = binWidth * (k + (m + 0.5) / counts[k]);  // midpoint rule in each bin
      Ring r;
      r.sinA = std::sin(a);
      r.cosA = std::cos(a);
      r.weight = 1.0 / (double(counts.size()) * counts[k]);
      double n = std::ceil(DE_TWO_PI * r.sinA / h - 1e-9);
      // The ring's closest approach to either pole; u-texels there are 1/sin(polar) narrower.
      const double nearPole = std::min(std::abs(polar - a), std::abs(DE_PI - polar - a));
      if (std::sin(std::min(nearPole, 0.5 * DE_PI)) < kPoleSin)
        n = std::max(n, std::ceil(spt * ringTexelLength(env, f, r.sinA, r.cosA)));
      r.nodes = std::max(kMinRingNodes, int(std::min(n, 1e8)));
      const double golden = 0.6180339887498949, i = double(rings.size());
      r.phase = (i * golden - std::floor(i * golden)) * DE_TWO_PI / r.nodes;
      rings.push_back(r);
    }
  return rings;
}

glm::dvec3 integrateRing(const Level0& env, const sh::Frame& f, const Ring& r, double maxLum) {
  constexpr int kBlock = 256;  // nodes per exact (co, si) restart; between restarts rotate by the step
  const glm::dvec3 p = r.sinA * f.t1, q = r.sinA * f.t2, c = r.cosA * f.b;
  const double step = DE_TWO_PI / r.nodes, cs = std::cos(step), ss = std::sin(step);
  alignas(16) double xs[kBlock + 1], ys[kBlock + 1], zs[kBlock + 1], us[kBlock + 1], vs[kBlock + 1];
  glm::dvec3 sum(0.0);
  for (int j0 = 0; j0 < r.nodes; j0 += kBlock) {
    const int n = std::min(kBlock, r.nodes - j0);
    double co = std::cos(r.phase + j0 * step), si = std::sin(r.phase + j0 * step);
    for (int j = 0; j < n; ++j) {
      const glm::dvec3 d = co * p + si * q + c;
      xs[j] = d.x, ys[j] = d.y, zs[j] = d.z;
      const double nc = co * cs - si * ss;  // complex multiply by exp(i step)
      si = si * cs + co * ss;
      co = nc;
    }
    xs[n] = xs[0], ys[n] = ys[0], zs[n] = zs[0];  // pad an odd count
    for (int j = 0; j < n; j += 2) {
      D2 u, v;
      latLong2(D2{xs[j], xs[j + 1]}, D2{ys[j], ys[j + 1]}, D2{zs[j], zs[j + 1]}, u, v);
      us[j] = u[0], us[j + 1] = u[1], vs[j] = v[0], vs[j + 1] = v[1];
    }
    for (int j = 0; j < n; ++j) sum += env.lookupUv(glm::dvec2(us[j], vs[j]), maxLum);
  }
  return sum / double(r.nodes);
}

}  // namespace

glm::dvec3 kernelExpectationClamped(const Environment& env, glm::dvec3 axis, double t, double samplesPerTexel,
                                    double maxLum, long* nodeCount) {
  const Level0 level(env);
  if (nodeCount) *nodeCount = 1;
  if (!level.valid()) return glm::dvec3(0.0);
  axis = sh::safeNormalize(axis, glm::dvec3(0.0, 1.0, 0.0));
  if (!(t > 0.0)) return level.lookup(axis, maxLum);
  t = std::min(t, 1.0);
  const double spt = samplesPerTexel > 0.0 && std::isfinite(samplesPerTexel) ? samplesPerTexel : 2.0;
  const sh::Frame f = sh::frameFromAxis(axis);
  const std::vector<Ring> rings = ringTable(level, f, t, spt);
  glm::dvec3 sum(0.0);
  long nodes = 0;
  for (const Ring& r : rings) {
    sum += r.weight * integrateRing(level, f, r, maxLum);
    nodes += r.nodes;
  }
  if (nodeCount) *nodeCount = nodes;
  return sum;
}

namespace {

// An sRGB code's linear value as the GPU's base colour texture holds it (srgbToLinear16).
const double* srgbTable() {
  static const auto table = [] {
    std::array<double, 256> t{};
    for (int i = 0; i < 256; ++i) t[size_t(i)] = srgbToLinear16(uint8_t(i)) / 65535.0;
    return t;
  }();
  return table.data();
}

glm::dvec2 transformed(const UvTransform& t, glm::dvec2 uv) {
  return sh::transformUv(glm::dvec4(glm::dvec3(t.row0), 0.0), glm::dvec4(glm::dvec3(t.row1), 0.0), uv);
}

const Texture* textureOf(const Scene& scene, int index) {
  return index >= 0 && index < int(scene.textures.size()) ? &scene.textures[size_t(index)] : nullptr;
}

}  // namespace

// textureLod(tex, uv, 0) with a linear-filter sampler: Vulkan's unnormalised x = u w - 0.5, wrap per axis
// (REPEAT, CLAMP_TO_EDGE, MIRRORED_REPEAT as the Vulkan spec defines them), UNORM texel / 255.
glm::dvec4 sampleTexture(const Texture& tex, glm::dvec2 uv) {
  const size_t nc = tex.channels == 4 ? 4 : 1;
  if (tex.width <= 0 || tex.height <= 0 || tex.texels.size() < size_t(tex.width) * tex.height * nc)
    return glm::dvec4(1.0);
  auto wrap = [](long i, long size, Wrap mode) {
    auto mod = [](long a, long m) {
      long r = a % m;
      return r < 0 ? r + m : r;
    };
    if (mode == Wrap::ClampToEdge) return std::clamp(i, 0l, size - 1);
    if (mode == Wrap::Repeat) return mod(i, size);
    long n = mod(i, 2 * size) - size;  // MIRRORED_REPEAT: (size - 1) - mirror((i mod 2 size) - size)
    return (size - 1) - (n >= 0 ? n : -(1 + n));
  };
  const double x = uv.x * tex.width - 0.5, y = uv.y * tex.height - 0.5;
  if (!(std::abs(x) < 1e15 && std::abs(y) < 1e15)) return glm::dvec4(0.0);
  const long ix = floorToLong(x), iy = floorToLong(y);
  const double ax = x - double(ix), ay = y - double(iy);
  const long x0 = wrap(ix, tex.width, tex.wrapS), x1 = wrap(ix + 1, tex.width, tex.wrapS);
  const long y0 = wrap(iy, tex.height, tex.wrapT), y1 = wrap(iy + 1, tex.height, tex.wrapT);
  const double* srgb = srgbTable();
  auto texel = [&](long tx, long ty) {
    const uint8_t* p = &tex.texels[(size_t(ty) * tex.width + tx) * nc];
    if (nc == 1) return glm::dvec4(p[0] / 255.0, p[0] / 255.0, p[0] / 255.0, 1.0);
    if (tex.srgb) return glm::dvec4(srgb[p[0]], srgb[p[1]], srgb[p[2]], p[3] / 255.0);
    return glm::dvec4(p[0], p[1], p[2], p[3]) / 255.0;
  };
  const glm::dvec4 top = texel(x0, y0) * (1.0 - ax) + texel(x1, y0) * ax;
  const glm::dvec4 bottom = texel(x0, y1) * (1.0 - ax) + texel(x1, y1) * ax;
  return top * (1.0 - ay) + bottom * ay;
}

double sampleRoughnessTexture(const Texture& tex, glm::dvec2 uv) { return sampleTexture(tex, uv).x; }

double hitRoughness(const Scene& scene, const Primitive& prim, glm::dvec2 uv, glm::dvec2 uv1,
                    const ShadingSettings& s) {
  const Material material =
      prim.material >= 0 && prim.material < int(scene.materials.size()) ? scene.materials[prim.material] : Material{};
  double materialT = material.roughnessFactor;
  if (const Texture* tex = textureOf(scene, material.roughnessTexture))
    materialT =
        double(material.roughnessOffset) +
        materialT * sampleRoughnessTexture(*tex, transformed(material.roughnessUv, material.roughnessSet ? uv1 : uv));
  const glm::dvec4 params(s.checkerA, s.checkerB, s.checkerScale, s.uniformRoughness);
  return sh::surfaceRoughness(uint32_t(s.roughnessMode), params, materialT, uv);
}

bool normalMapped(const Scene& scene, const Primitive& prim, const ShadingSettings& s) {
  return s.normalMaps && prim.material >= 0 && prim.material < int(scene.materials.size()) &&
         textureOf(scene, scene.materials[size_t(prim.material)].normalTexture) &&
         prim.tangents.size() == prim.vertices.size() && !prim.tangents.empty();
}

ShadingPoint shadingPoint(const Scene& scene, const Primitive& prim, const SurfacePoint& sp, bool frontFace,
                          glm::dvec3 v, const ShadingSettings& s) {
  // shade.frag, line for line.
  const Material material =
      prim.material >= 0 && prim.material < int(scene.materials.size()) ? scene.materials[prim.material] : Material{};
  ShadingPoint out;
  out.n = sh::safeNormalize(sp.normal, -v);
  out.uv = prim.hasUv ? sp.uv : sh::fallbackUv(sp.position, glm::dvec3(prim.bounds.center()));
  out.uv1 = prim.uv1.empty() ? out.uv : sp.uv1;
  if (normalMapped(scene, prim, s)) {
    const glm::dvec4 texel = sampleTexture(scene.textures[size_t(material.normalTexture)],
                                           transformed(material.normalUv, material.normalSet ? out.uv1 : out.uv));
    out.n = sh::perturbNormal(out.n, sp.tangent, glm::dvec3(texel), double(material.normalScale));
  }
  if (!frontFace) out.n = -out.n;
  out.t = hitRoughness(scene, prim, out.uv, out.uv1, s);
  if (s.tint == DE_TINT_BASECOLOR) {
    const Texture* tex = textureOf(scene, material.baseColorTexture);
    const glm::dvec4 texel =
        tex ? sampleTexture(*tex, transformed(material.baseColorUv, material.baseColorSet ? out.uv1 : out.uv))
            : glm::dvec4(1.0);
    out.tint = sh::tintReflection(glm::dvec3(1.0), glm::dvec4(material.baseColorFactor), texel);
  }
  return out;
}

glm::dvec3 kernelExpectation(const Environment& env, glm::dvec3 axis, double t, double samplesPerTexel) {
  return kernelExpectationClamped(env, axis, t, samplesPerTexel, 0.0, nullptr);
}

SurfacePoint interpolateHit(const Primitive& prim, uint32_t triangle, double b1, double b2) {
  const double w[3] = {1.0 - b1 - b2, b1, b2};
  SurfacePoint p;
  const bool tangents = !prim.tangents.empty(), uv1 = !prim.uv1.empty();
  for (int k = 0; k < 3; ++k) {
    const uint32_t i = prim.indices[3 * size_t(triangle) + k];
    const Vertex& vert = prim.vertices[i];
    p.position += w[k] * glm::dvec3(vert.position);
    p.normal += w[k] * glm::dvec3(vert.normal);
    p.uv += w[k] * glm::dvec2(vert.uv);
    if (tangents) p.tangent += w[k] * glm::dvec4(prim.tangents[i]);
    if (uv1) p.uv1 += w[k] * glm::dvec2(prim.uv1[i]);
  }
  return p;
}

namespace {

// The barycentric weights (b1, b2) of the point where the ray o + s d meets the plane of triangle
// (p0, p1, p2), inside the triangle or not: what perspective-correct interpolation gives at a pixel
// centre, also where the rasteriser's snapped edges put the centre just outside the exact triangle.
glm::dvec2 planeBarycentrics(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& p0, const glm::dvec3& p1,
                             const glm::dvec3& p2) {
  const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0, pv = glm::cross(d, e2);
  const double det = glm::dot(e1, pv);
  if (!(std::abs(det) > 0.0) || !std::isfinite(det)) return glm::dvec2(1.0 / 3.0);  // seen exactly edge-on
  const glm::dvec3 tv = o - p0, qv = glm::cross(tv, e1);
  return glm::dvec2(glm::dot(tv, pv) / det, glm::dot(d, qv) / det);
}

struct PixelTracer {
  const Scene& scene;
  const Environment& env;
  const ShadingSettings& shading;
  const ReferenceOptions& options;
  const RasterGrid grid;
  const std::vector<RasterHit> hits;  // the rasteriser's nearest fragment per output pixel
  const Level0 level;
  const glm::dmat4 invViewProj;
  const glm::dvec3 eye;
  const glm::dvec2 envRot;  // kernel.glsl envFromWorld: world directions into the map's frame

  glm::dvec4 trace(int px, int py) const {
    // The centre of the frame's pixel this output pixel stands for.
    const double fx = double(grid.k) * px + grid.offset + 0.5, fy = double(grid.k) * py + grid.offset + 0.5;
    const glm::dvec2 ndc(fx / grid.targetWidth * 2.0 - 1.0, fy / grid.targetHeight * 2.0 - 1.0);
    glm::dvec4 nearH = invViewProj * glm::dvec4(ndc, 0.0, 1.0), farH = invViewProj * glm::dvec4(ndc, 1.0, 1.0);
    const glm::dvec3 nearP = glm::dvec3(nearH) / nearH.w, farP = glm::dvec3(farH) / farH.w;
    const glm::dvec3 dir = glm::normalize(farP - nearP);
    const RasterHit& hit = hits[size_t(py) * grid.width + px];
    if (!hit.hit()) {
      if (!shading.background || !level.valid()) return glm::dvec4(0.0);
      const glm::dvec3 d = sh::envFromWorld(dir, envRot);
      const double tb = std::min(double(shading.backgroundRoughness), 1.0);
      // background.frag: opaque; sharp: one lookup, unclamped; blurred: the kernel at T about the view ray
      // (kernel.glsl shadeBackground), each lookup clamped as the estimators do.
      if (tb > 0.0)
        return glm::dvec4(
            kernelExpectationClamped(env, d, tb, options.samplesPerTexel, shading.luminanceClamp, nullptr), 1.0);
      return glm::dvec4(level.lookup(d, 0.0), 1.0);
    }
    const Primitive& prim = scene.primitives[size_t(hit.primitive)];
    const uint32_t* tri = &prim.indices[3 * size_t(hit.triangle)];
    const glm::dvec2 bary =
        planeBarycentrics(eye, dir, glm::dvec3(prim.vertices[tri[0]].position),
                          glm::dvec3(prim.vertices[tri[1]].position), glm::dvec3(prim.vertices[tri[2]].position));
    const SurfacePoint sp = interpolateHit(prim, uint32_t(hit.triangle), bary.x, bary.y);
    const glm::dvec3 v = glm::normalize(sp.position - eye);
    const ShadingPoint p = shadingPoint(scene, prim, sp, hit.frontFace, v, shading);
    const double t = p.t;
    const double maxLum = shading.luminanceClamp;
    // shadeDiffused's first lines: n and v into the map's frame (envFromWorld), then the reflection.
    const glm::dvec3 vm = sh::envFromWorld(v, envRot);
    const glm::dvec3 ns = sh::faceViewer(sh::envFromWorld(p.n, envRot), vm);
    const glm::dvec3 r = sh::reflectRay(vm, ns);
    if (!level.valid()) return glm::dvec4(0.0, 0.0, 0.0, 1.0);
    if (t <= 0.0) return glm::dvec4(p.tint * level.lookup(r, maxLum), 1.0);
    const glm::dvec3 b = sh::coneAxis(ns, r, t);
    return glm::dvec4(p.tint * kernelExpectationClamped(env, b, t, options.samplesPerTexel, maxLum, nullptr), 1.0);
  }
};

}  // namespace

ImageRGBA renderReference(const Scene& scene, const Environment& env, const CameraMatrices& camera,
                          const ShadingSettings& shading, const ReferenceOptions& options) {
  ImageRGBA image;
  image.width = std::max(0, options.width);
  image.height = std::max(0, options.height);
  image.rgba.assign(size_t(image.width) * image.height * 4, 0.0f);
  if (image.width == 0 || image.height == 0) {
    if (options.progress) options.progress(1.0);
    return image;
  }
  // The frame the output samples: itself, or the error view's reduced grid of a bigger one.
  RasterGrid grid = RasterGrid::full(image.width, image.height);
  if (options.targetWidth > 0 && options.targetHeight > 0)
    grid = RasterGrid{options.targetWidth, options.targetHeight, std::max(1, options.gridK),
                      options.gridOffset,  image.width,          image.height};
  const PixelTracer tracer{scene,
                           env,
                           shading,
                           options,
                           grid,
                           rasterizeScene(scene, camera.viewProj, grid, options.subPixelBits),
                           Level0(env),
                           glm::dmat4(camera.invViewProj),
                           glm::dvec3(camera.eye),
                           envRotationCosSin(shading.envRotationDeg)};

  // Pixels by parallelFor, 8 at a time (a cancellation waits for at most that); each pixel depends on
  // nothing else, so any thread count gives the same image.
  ParallelOptions po;
  po.threads = options.threads;
  po.chunk = 8;
  po.progress = options.progress;  // the caller watches and reports; else it takes pixels too
  if (options.cancel) po.stop = [c = options.cancel] { return c->load(); };
  const int64_t pixels = int64_t(image.width) * image.height;
  const int64_t done = parallelFor(0, pixels, po, [&](int64_t i, int) {
    const glm::dvec4 c = tracer.trace(int(i % image.width), int(i / image.width));
    for (int k = 0; k < 4; ++k) image.rgba[size_t(i) * 4 + k] = float(c[k]);
  });
  if (done < pixels) return ImageRGBA{};  // cancelled
  return image;
}

}  // namespace diffenv
