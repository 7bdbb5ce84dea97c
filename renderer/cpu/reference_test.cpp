// reference_test.cpp — the ground truth: known integrals, independent quadrature and Monte Carlo, the shader mirror.
#include "renderer/cpu/reference.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "renderer/core/shading.h"
#include "renderer/io/test_environment.h"

namespace diffenv {
namespace {
namespace sh = shading;
using glm::dvec2;
using glm::dvec3;

// Realistic high contrast: dim sky and ground, 60 random bright rectangles (some across the u = 0/1 seam,
// some at the poles) and a sun of 0.6 degrees radius at 40000.
const Environment& highContrastEnv() {
  static const Environment env = [] {
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    struct Rect {
      double u0, v0, du, dv;
      dvec3 c;
    };
    std::vector<Rect> rects;
    for (int i = 0; i < 60; ++i) {
      // Drawn in a fixed order (function arguments are unsequenced), the same with every compiler.
      double d[10];
      for (double& x : d) x = u01(rng);
      double u0 = i < 4 ? 0.97 : d[0], v0 = i >= 4 && i < 8 ? (i % 2 ? 0.0 : 0.97) : d[1] * 0.95;
      rects.push_back({u0, v0, 0.005 + 0.15 * d[2] * d[3], 0.01 + 0.1 * d[4] * d[5],
                       dvec3(d[6], d[7], d[8]) * (0.5 + 30.0 * d[9] * d[9])});
    }
    const dvec3 sun = sh::latLongToDir(glm::dvec2(0.3, 0.22));
    return environmentFrom(1024, 512, [=](dvec3 d, glm::dvec2 uv) {
      dvec3 c =
          d.y > 0 ? dvec3(0.2, 0.3, 0.6) * (0.3 + d.y) : dvec3(0.12, 0.1, 0.08) * (1.0 + 0.5 * std::sin(40 * uv.x));
      for (const Rect& r : rects)
        if (std::fmod(uv.x - r.u0 + 1.0, 1.0) < r.du && uv.y >= r.v0 && uv.y < r.v0 + r.dv) c += r.c;
      if (glm::dot(d, sun) > std::cos(0.6 * DE_PI / 180)) c += dvec3(40000, 36000, 30000);
      return c;
    });
  }();
  return env;
}

double relDiff(dvec3 a, dvec3 b) {
  dvec3 d = glm::abs(a - b);
  return std::max(d.x, std::max(d.y, d.z)) / std::max(std::abs(b.x), std::max(std::abs(b.y), std::abs(b.z)));
}

// The second, independent quadrature: Gauss-Legendre 4-point panels in both a and th, another frame
// orientation, the kernel.glsl lookups (dirToLatLong + sampleLevel). `weight(a)` is the density in a
// (1 for the paper's kernel). Rings near a pole get enough nodes for the narrow texels there.
dvec3 gaussKernel(const Environment& env, dvec3 axis, double t, double density, double (*weight)(double)) {
  static const double x4[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static const double w4[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  const EnvLevel& l0 = env.levels[0];
  const double A = sh::coneHalfAngle(t), h = DE_PI / l0.height / density;
  sh::Frame f = sh::frameFromAxis(axis);
  const dvec3 t1 = 0.6 * f.t1 + 0.8 * f.t2, t2 = -0.8 * f.t1 + 0.6 * f.t2;
  const double polar = std::acos(std::clamp(axis.y, -1.0, 1.0));
  // Near a pole u-texels are 1/sin(polar) narrower: refine a by the cone's worst stretch (up to 1/sin A).
  const double coneToPole = std::max(0.0, std::min(polar, DE_PI - polar) - A);
  const double radial = 1.0 / std::max(std::sin(std::min(coneToPole, 0.5 * DE_PI)), std::sin(A));
  const int pa = std::max(2, int(std::ceil(A * radial / (4 * h))));
  dvec3 sum(0.0);
  double wsum = 0.0;
  for (int i = 0; i < pa; ++i)
    for (int k = 0; k < 4; ++k) {
      const double a = (i + 0.5 + 0.5 * x4[k]) * A / pa, wa = w4[k] * weight(a);
      const double pole = std::min(std::abs(polar - a), std::abs(DE_PI - polar - a));
      const double stretch = 1.0 / std::max(std::sin(std::min(pole, 0.5 * DE_PI)), std::sin(a));
      const int pt = std::max(4, int(std::ceil(DE_TWO_PI * std::sin(a) * stretch / (4 * h))));
      dvec3 ring(0.0);
      for (int j = 0; j < pt; ++j)
        for (int m = 0; m < 4; ++m) {
          const double th = (j + 0.5 + 0.5 * x4[m]) * DE_TWO_PI / pt;
          ring += w4[m] * sampleLevel(l0, sh::dirToLatLong(std::sin(a) * (std::cos(th) * t1 + std::sin(th) * t2) +
                                                           std::cos(a) * axis));
        }
      sum += wa * ring / (2.0 * pt);
      wsum += wa;
    }
  return sum / wsum;
}
double paperWeight(double) { return 1.0; }
double solidAngleWeight(double a) { return std::sin(a); }  // the wrong kernel: uniform in solid angle

// Named axes: generic, the poles and next to them, across the u = 0/1 seam, into the sun.
struct NamedAxis {
  const char* name;
  dvec3 d;
};
const std::vector<NamedAxis>& testAxes() {
  static const std::vector<NamedAxis> axes = {
      {"generic", glm::normalize(dvec3(0.3, 0.1, -0.9))},
      {"north pole", dvec3(0, 1, 0)},
      {"1 deg from N", sh::latLongToDir(glm::dvec2(0.1, 1.0 / 180))},
      {"south 3 deg", sh::latLongToDir(glm::dvec2(0.7, 177.0 / 180))},
      {"u seam", sh::latLongToDir(glm::dvec2(0.0, 0.45))},
      {"sun", sh::latLongToDir(glm::dvec2(0.3, 0.22))},
      {"sun edge", sh::latLongToDir(glm::dvec2(0.3 + 0.6 / 360 / std::sin(0.22 * DE_PI), 0.22))}};
  return axes;
}

TEST(Reference, ConstantEnvironmentIsExact) {
  Environment env = environmentFrom(64, 32, [](dvec3, glm::dvec2) { return dvec3(1.5, 2.5, 0.5); });
  for (double t : {0.0, 1e-6, 0.01, 0.3, 0.77, 1.0})
    for (const NamedAxis& a : testAxes())
      EXPECT_LT(relDiff(kernelExpectation(env, a.d, t, 2.0), dvec3(1.5, 2.5, 0.5)), 1e-12);
}

TEST(Reference, LinearEnvironmentMatchesClosedForm) {
  // L(d) = c + g.d per channel: E = c + (g.b) sin(A)/A, as E[cos a] = sin(A)/A and E[sin a cos th] = 0.
  const dvec3 c(2.0, 1.5, 1.0), gx(0.5, -0.7, 0.3), gy(-0.2, 0.6, 0.5), gz(0.9, 0.1, -0.4);
  auto L = [&](dvec3 d) { return c + dvec3(glm::dot(gx, d), glm::dot(gy, d), glm::dot(gz, d)); };
  Environment env = environmentFrom(2048, 1024, [&](dvec3 d, glm::dvec2) { return L(d); });
  double worst = 0.0;
  for (double t : {0.01, 0.1, 0.25, 0.5, 0.8, 1.0})
    for (const NamedAxis& a : testAxes()) {
      double A = sh::coneHalfAngle(t), k = std::sin(A) / A;
      dvec3 exact = c + (L(a.d) - c) * k;
      worst = std::max(worst, relDiff(kernelExpectation(env, a.d, t, 2.0), exact));
    }
  printf("linear environment 2048x1024: worst relative error %.2e\n", worst);
  EXPECT_LT(worst, 1e-5);
}

TEST(Reference, TinyConeIsThePointLookup) {
  // Validates the fast lat-long coordinates and the inlined bilinear fetch against kernel.glsl + sampleLevel.
  const Environment& env = highContrastEnv();
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int i = 0; i < 20000; ++i) {
    dvec3 d = glm::normalize(dvec3(g(rng), g(rng), g(rng)));
    if (i < 8) d = dvec3(i & 1 ? 1e-300 : 0.0, i & 2 ? -1.0 : 1.0, i & 4 ? -0.0 : 0.0);
    dvec3 point = sampleLevel(env.levels[0], sh::dirToLatLong(d));
    // ~1e-16 in u times 1024 texels times neighbour contrasts up to 4e5 (the sun's edge).
    EXPECT_LT(relDiff(kernelExpectation(env, d, 0.0, 2.0), point), 1e-10) << i;
    // (At a pole the lookup depends on the direction of approach, so a cone there averages row 0.)
    if (i >= 8) { EXPECT_LT(relDiff(kernelExpectation(env, d, 1e-12, 2.0), point), 1e-7) << i; }
  }
}

TEST(Reference, AgreesWithIndependentQuadrature) {
  // Default density (2 nodes per texel) against Gauss-Legendre panels at 4x the density (16x the nodes).
  const Environment& env = highContrastEnv();
  const dvec3 sun = testAxes()[5].d;
  double worst = 0.0, worstSun = 0.0;
  printf("%-13s", "axis \\ t");
  const double ts[] = {0.01, 0.1, 0.25, 0.5, 0.8, 1.0};
  for (double t : ts) printf(" %9.2f", t);
  printf("\n");
  // The 42 cells on all hardware threads (the check rule costs ~1 s per cell at t = 1).
  const auto& axes = testAxes();
  std::vector<double> diff(axes.size() * 6);
  std::atomic<size_t> next{0};
  auto work = [&] {
    for (size_t i; (i = next++) < diff.size();)
      diff[i] = relDiff(kernelExpectation(env, axes[i / 6].d, ts[i % 6], 2.0),
                        gaussKernel(env, axes[i / 6].d, ts[i % 6], 8.0, paperWeight));
  };
  std::vector<std::thread> pool(std::max(1u, std::thread::hardware_concurrency()));
  for (std::thread& th : pool) th = std::thread(work);
  for (std::thread& th : pool) th.join();
  for (size_t i = 0; i < diff.size(); ++i) {
    if (i % 6 == 0) printf("%-13s", axes[i / 6].name);
    // Cones that hold the 0.6 degree sun (40000 against a sky of 0.1 .. 30): a 3.4-texel peak.
    bool hasSun = std::acos(std::min(1.0, glm::dot(axes[i / 6].d, sun))) < sh::coneHalfAngle(ts[i % 6]) + 0.02;
    printf(" %8.1e%s%s", diff[i], hasSun ? "*" : " ", i % 6 == 5 ? "\n" : "");
    (hasSun ? worstSun : worst) = std::max(hasSun ? worstSun : worst, diff[i]);
  }
  printf("worst %.1e, with the sun in the cone (*) %.1e\n", worst, worstSun);
  EXPECT_LT(worst, 1e-3);
  EXPECT_LT(worstSun, 1e-2);
}

TEST(Reference, AgreesWithMonteCarlo) {
  // 10^7 draws of the GPU's own sampler (sampleKernel on randIndependent): |quadrature - MC| within 5 SE.
  const Environment& env = highContrastEnv();
  struct Point {
    int axis;
    double t;
  };
  for (Point p : {Point{0, 0.25}, Point{5, 0.1}, Point{1, 0.5}, Point{4, 1.0}}) {
    const dvec3 axis = testAxes()[p.axis].d;
    sh::Frame f = sh::frameFromAxis(axis);
    const uint32_t n = 10000000;
    dvec3 sum(0.0), sum2(0.0);
    for (uint32_t i = 0; i < n; ++i) {
      dvec3 c = sampleLevel(env.levels[0],
                            sh::dirToLatLong(sh::sampleKernel(f, p.t, sh::randIndependent(1234u, i >> 16, i))));
      sum += c;
      sum2 += c * c;
    }
    dvec3 mean = sum / double(n), se = glm::sqrt(glm::max(sum2 / double(n) - mean * mean, 0.0) / double(n));
    dvec3 q = kernelExpectation(env, axis, p.t, 2.0);
    printf("MC %-8s t=%.2f: quad %.6g  MC %.6g  SE %.2e (%.1e rel)  |diff|/SE %.2f\n", testAxes()[p.axis].name, p.t,
           q.x, mean.x, se.x, se.x / mean.x, std::abs(q.x - mean.x) / se.x);
    for (int k = 0; k < 3; ++k) EXPECT_LT(std::abs(q[k] - mean[k]), 5.0 * se[k]) << testAxes()[p.axis].name;
  }
}

TEST(Reference, WrongKernelIsDetected) {
  // A cone uniform in solid angle (density sin a in a) differs from the paper's kernel by far more than
  // the quadrature's error, while the same independent rule agrees for the right kernel.
  const Environment& env = highContrastEnv();
  for (const NamedAxis& a : testAxes()) {
    dvec3 ours = kernelExpectation(env, a.d, 0.25, 2.0);
    double right = relDiff(ours, gaussKernel(env, a.d, 0.25, 4.0, paperWeight));
    double wrong = relDiff(ours, gaussKernel(env, a.d, 0.25, 4.0, solidAngleWeight));
    printf("%-13s t=0.25: paper's kernel %.1e, uniform cone %.1e\n", a.name, right, wrong);
    EXPECT_GT(wrong, 0.01) << a.name;
    EXPECT_GT(wrong, 30.0 * right) << a.name;
  }
}

TEST(Reference, ClampIsPerLookup) {
  const Environment& env = highContrastEnv();
  dvec3 axis = testAxes()[5].d;  // the sun: clamping each lookup, not the mean
  dvec3 clamped = kernelExpectationClamped(env, axis, 0.05, 2.0, 10.0, nullptr);
  double lum = 0.2126 * clamped.x + 0.7152 * clamped.y + 0.0722 * clamped.z;
  EXPECT_LE(lum, 10.0 + 1e-9);
  EXPECT_GT(lum, 1.0);
  EXPECT_EQ(kernelExpectationClamped(env, axis, 0.05, 2.0, 0.0, nullptr), kernelExpectation(env, axis, 0.05, 2.0));
}

TEST(Reference, RoughnessTextureMirrorsVulkanSampler) {
  Texture tex;
  tex.width = 4;
  tex.height = 2;
  tex.texels = {0, 51, 102, 153, 204, 255, 0, 255};
  auto at = [&](double u, double v) { return sampleRoughnessTexture(tex, glm::dvec2(u, v)); };
  EXPECT_NEAR(at(0.125, 0.25), 0.0, 1e-15);  // texel centres
  EXPECT_NEAR(at(0.625, 0.75), 0.0, 1e-15);
  EXPECT_NEAR(at(0.375, 0.25), 0.2, 1e-15);
  EXPECT_NEAR(at(0.25, 0.25), 0.1, 1e-15);  // halfway between texels 0 and 1
  EXPECT_NEAR(at(0.25, 0.5), 0.5 * (0.1 + 0.9), 1e-15);
  EXPECT_NEAR(at(0.0, 0.25), 0.5 * (0.0 + 0.6), 1e-15);  // REPEAT: texel 3 left of 0
  EXPECT_NEAR(at(0.0, 0.0), 0.5 * (0.3 + 0.9), 1e-15);   // ... and row 1 above row 0
  tex.wrapS = Wrap::ClampToEdge;
  tex.wrapT = Wrap::ClampToEdge;
  EXPECT_NEAR(at(0.0, 0.25), 0.0, 1e-15);
  EXPECT_NEAR(at(1.1, 0.25), 0.6, 1e-15);
  EXPECT_NEAR(at(-3.0, 1.0), 0.8, 1e-15);
  tex.wrapS = Wrap::MirroredRepeat;  // ... 1 0 | 0 1 2 3 | 3 2 ...
  EXPECT_NEAR(at(-0.125, 0.25), 0.0, 1e-15);
  EXPECT_NEAR(at(-0.375, 0.25), 0.2, 1e-15);
  EXPECT_NEAR(at(1.125, 0.25), 0.6, 1e-15);
  EXPECT_NEAR(at(1.0, 0.25), 0.6, 1e-15);
  EXPECT_NEAR(at(1.875, 0.25), 0.0, 1e-15);
  EXPECT_NEAR(at(2.125, 0.25), 0.0, 1e-15);
}

// Four-channel textures: UNORM per channel; sRGB decoded per texel before filtering (the GPU's 16-bit copy).
TEST(Reference, ColourTexturesMirrorVulkanSampler) {
  Texture tex;
  tex.width = 2;
  tex.height = 1;
  tex.channels = 4;
  tex.texels = {0, 51, 255, 255, 255, 102, 0, 0};
  EXPECT_LT(glm::distance(sampleTexture(tex, {0.25, 0.5}), glm::dvec4(0, 0.2, 1, 1)), 1e-15);
  EXPECT_LT(glm::distance(sampleTexture(tex, {0.5, 0.5}), glm::dvec4(0.5, 0.3, 0.5, 0.5)), 1e-15);
  tex.srgb = true;
  const double l51 = srgbToLinear16(51) / 65535.0, l102 = srgbToLinear16(102) / 65535.0;
  EXPECT_NEAR(l51, std::pow((0.2 + 0.055) / 1.055, 2.4), 1e-5);
  EXPECT_LT(glm::distance(sampleTexture(tex, {0.5, 0.5}), glm::dvec4(0.5, 0.5 * (l51 + l102), 0.5, 0.5)), 1e-15);
  EXPECT_EQ(srgbToLinear16(0), 0);
  EXPECT_EQ(srgbToLinear16(255), 65535);
  EXPECT_EQ(srgbToLinear16(10), uint16_t(std::lround(10.0 / 255.0 / 12.92 * 65535.0)));  // the linear segment
}

// A 2 x 1 one-channel texture, 0 and 1, clamped at the edges.
Texture blackAndWhite() {
  Texture t;
  t.width = 2;
  t.height = 1;
  t.texels = {0, 255};
  t.wrapS = t.wrapT = Wrap::ClampToEdge;
  return t;
}

// One primitive, one material (index 0), its textures; bounds updated.
Scene sceneOf(const Primitive& p, const Material& m, std::vector<Texture> textures) {
  Scene s;
  s.textures = std::move(textures);
  s.materials.push_back(m);
  s.primitives.push_back(p);
  updateBounds(s);
  return s;
}

// shadingPoint, as shade.frag: the normal map in the interpolated frame, then the back face's reversal; the
// roughness texture at its transformed UV; the tint = factor x base colour texel.
TEST(Reference, ShadingPointAppliesNormalMapsAndTint) {
  Primitive p;
  for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)})
    p.vertices.push_back(Vertex{glm::vec3(c, 0.0f), glm::vec3(0, 0, 1), c * 0.5f + 0.5f});
  p.indices = {0, 1, 2, 0, 2, 3};
  p.hasUv = true;
  p.tangents.assign(4, glm::vec4(1, 0, 0, 1));
  p.material = 0;
  Texture normal;  // one texel: m = (0.6, 0, 0.8) in (t, b, n)
  normal.width = normal.height = 1;
  normal.channels = 4;
  normal.texels = {204, 128, 230, 255};
  Texture rough = blackAndWhite();
  Texture base = normal;
  base.srgb = true;
  base.texels = {255, 128, 0, 255};
  Material m;
  m.normalTexture = 0;
  m.normalScale = 0.5f;
  m.roughnessTexture = 1;
  m.roughnessUv.row0 = glm::vec3(0.0f, 0.0f, 0.75f);  // u' = 0.75 everywhere: texel 1's half
  m.baseColorTexture = 2;
  m.baseColorFactor = glm::vec4(0.5f, 1.0f, 1.0f, 1.0f);
  m.doubleSided = true;
  Scene s = sceneOf(p, m, {normal, rough, base});
  ShadingSettings on;
  on.tint = DE_TINT_BASECOLOR;
  const SurfacePoint sp = interpolateHit(s.primitives[0], 0, 0.25, 0.25);
  EXPECT_EQ(sp.tangent, glm::dvec4(1, 0, 0, 1));
  const dvec3 v(0, 0, -1);
  const ShadingPoint a = shadingPoint(s, s.primitives[0], sp, true, v, on);
  const double mx = (2.0 * 204 / 255 - 1) * 0.5, my = (2.0 * 128 / 255 - 1) * 0.5, mz = 2.0 * 230 / 255 - 1;
  EXPECT_LT(glm::distance(a.n, glm::normalize(dvec3(mx, my, mz))), 1e-15);
  EXPECT_NEAR(a.t, 1.0, 1e-15);  // factor 1 x the texture at u' = 0.75: x = 1.0, exactly texel 1
  EXPECT_LT(glm::distance(a.tint, dvec3(0.5, srgbToLinear16(128) / 65535.0, 0.0)), 1e-15);
  const ShadingPoint back = shadingPoint(s, s.primitives[0], sp, false, -v, on);
  EXPECT_EQ(back.n, -a.n);
  // --no-normal-maps and no tint: the interpolated normal, no tint; the tangents alone change nothing.
  ShadingSettings off;
  off.normalMaps = false;
  const ShadingPoint b = shadingPoint(s, s.primitives[0], sp, true, v, off);
  EXPECT_EQ(b.n, dvec3(0, 0, 1));
  EXPECT_EQ(b.tint, dvec3(1.0));
  EXPECT_TRUE(normalMapped(s, s.primitives[0], on));
  EXPECT_FALSE(normalMapped(s, s.primitives[0], off));
  s.primitives[0].tangents.clear();
  EXPECT_FALSE(normalMapped(s, s.primitives[0], on));
}

// Each texture at the UV set it names (TEXCOORD_1: Primitive::uv1, interpolated like uv), and the roughness
// offset of spec-gloss materials: t = offset + factor x texel. A primitive without uv1 reads set 0 there.
TEST(Reference, ShadingPointReadsEachTexturesUvSet) {
  Primitive p;
  for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)}) {
    p.vertices.push_back(Vertex{glm::vec3(c, 0.0f), glm::vec3(0, 0, 1), glm::vec2(0.0f)});  // set 0: texel 0
    p.uv1.push_back(glm::vec2(1.0f));                                                       // set 1: texel 1
  }
  p.indices = {0, 1, 2, 0, 2, 3};
  p.hasUv = true;
  p.material = 0;
  Texture rough = blackAndWhite();
  Texture base = rough;
  base.channels = 4;
  base.texels = {0, 0, 0, 255, 255, 255, 255, 255};
  Material m;
  m.roughnessTexture = 0;
  m.roughnessSet = 1;
  m.roughnessFactor = 0.6f;
  m.roughnessOffset = 0.25f;
  m.baseColorTexture = 1;
  Scene s = sceneOf(p, m, {rough, base});
  ShadingSettings tint;
  tint.tint = DE_TINT_BASECOLOR;
  const SurfacePoint sp = interpolateHit(s.primitives[0], 0, 0.25, 0.25);
  EXPECT_EQ(sp.uv1, dvec2(1.0));
  ShadingPoint a = shadingPoint(s, s.primitives[0], sp, true, dvec3(0, 0, -1), tint);
  EXPECT_EQ(a.uv1, dvec2(1.0));
  EXPECT_NEAR(a.t, 0.25 + 0.6f * 1.0, 1e-7);  // set 1: texel 1
  EXPECT_EQ(a.tint, dvec3(0.0));              // the base colour on set 0: texel 0
  s.materials[0].baseColorSet = 1;
  a = shadingPoint(s, s.primitives[0], sp, true, dvec3(0, 0, -1), tint);
  EXPECT_EQ(a.tint, dvec3(1.0));
  // Without TEXCOORD_1 the set-1 slots read TEXCOORD_0.
  s.primitives[0].uv1.clear();
  const SurfacePoint sp0 = interpolateHit(s.primitives[0], 0, 0.25, 0.25);
  a = shadingPoint(s, s.primitives[0], sp0, true, dvec3(0, 0, -1), tint);
  EXPECT_EQ(a.uv1, a.uv);
  EXPECT_NEAR(a.t, 0.25, 1e-7);
  EXPECT_EQ(a.tint, dvec3(0.0));
}

// ---- renderReference ------------------------------------------------------------------------------------

// A small environment for renders (cheap quadrature): sky gradient, a few bright blocks.
const Environment& smallEnv() {
  static const Environment env = environmentFrom(128, 64, [](dvec3 d, glm::dvec2 uv) {
    dvec3 c = dvec3(0.3, 0.4, 0.7) * (1.2 + d.y) + dvec3(0.2 * d.x, 0.0, 0.1 * d.z);
    if (std::fmod(uv.x * 6.0, 1.0) < 0.3 && uv.y > 0.3 && uv.y < 0.45) c += dvec3(8.0, 6.0, 3.0);
    return c;
  });
  return env;
}

struct Render {
  Scene scene = makeSphereScene();
  const Environment* env = &smallEnv();
  OrbitCamera cam = defaultCamera(scene);
  ShadingSettings shading;
  ReferenceOptions options;
  Render() {
    cam.distance = 3.1;  // bounding radii (1 for the unit sphere): the sphere fills most of the height
    options.width = 48;
    options.height = 27;
    shading.roughnessMode = RoughnessMode::Uniform;
  }
  CameraMatrices matrices() const { return cameraMatrices(cam, options.width, options.height); }
  ImageRGBA run() const { return renderReference(scene, *env, matrices(), shading, options); }
  // The pixel's view ray, computed here from the matrices, and its analytic hit on the unit sphere.
  dvec3 rayDir(int x, int y, dvec3* eye) const {
    CameraMatrices m = matrices();
    glm::dmat4 inv(m.invViewProj);
    glm::dvec4 n = inv * glm::dvec4((x + 0.5) / options.width * 2 - 1, (y + 0.5) / options.height * 2 - 1, 0, 1);
    glm::dvec4 f = inv * glm::dvec4((x + 0.5) / options.width * 2 - 1, (y + 0.5) / options.height * 2 - 1, 1, 1);
    *eye = dvec3(m.eye);
    return glm::normalize(dvec3(f) / f.w - dvec3(n) / n.w);
  }
  double sphereDisc(int x, int y, dvec3* hit) const {
    dvec3 eye, d = rayDir(x, y, &eye);
    double b = glm::dot(eye, d), disc = b * b - glm::dot(eye, eye) + 1.0;
    *hit = eye + (-b - std::sqrt(std::max(disc, 0.0))) * d;
    return disc;
  }
};
glm::dvec4 pixel(const ImageRGBA& im, int x, int y) {
  const float* p = &im.rgba[(size_t(y) * im.width + x) * 4];
  return glm::dvec4(p[0], p[1], p[2], p[3]);
}

TEST(Reference, ConstantEnvironmentRendersTheConstant) {
  Render r;
  Environment env = environmentFrom(64, 32, [](dvec3, glm::dvec2) { return dvec3(0.25, 0.5, 2.0); });
  r.env = &env;
  r.shading.uniformRoughness = 0.3f;
  ImageRGBA im = r.run();
  int model = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      glm::dvec4 p = pixel(im, x, y);
      EXPECT_LT(relDiff(dvec3(p), dvec3(0.25, 0.5, 2.0)), 1e-6);
      EXPECT_EQ(p.w, 1.0);  // model and (opaque, as background.frag) background
      dvec3 hit;
      model += r.sphereDisc(x, y, &hit) > 0.05;
    }
  EXPECT_GT(model, 200);
}

TEST(Reference, MirrorIsTheReflectedLookup) {
  Render r;
  Environment smooth = environmentFrom(
      256, 128, [](dvec3 d, glm::dvec2) { return dvec3(1.0 + 0.5 * d.x, 1.0 + 0.3 * d.y * d.y, 1.2 - d.z); });
  r.env = &smooth;
  r.shading.uniformRoughness = 0.0f;
  ImageRGBA im = r.run();
  const EnvLevel& l0 = r.env->levels[0];
  int model = 0, background = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      dvec3 hit, eye, dir = r.rayDir(x, y, &eye);
      double disc = r.sphereDisc(x, y, &hit);
      glm::dvec4 p = pixel(im, x, y);
      if (disc < -0.05) {
        EXPECT_LT(relDiff(dvec3(p), sampleLevel(l0, sh::dirToLatLong(dir))), 1e-6);
        ++background;
      } else if (disc > 0.05 && glm::dot(hit, glm::normalize(hit - eye)) < -0.2) {
        dvec3 v = glm::normalize(hit - eye), refl = v - 2.0 * glm::dot(v, hit) * hit;  // about the exact normal
        EXPECT_LT(relDiff(dvec3(p), sampleLevel(l0, sh::dirToLatLong(refl))), 5e-3) << x << " " << y;  // tessellation
        EXPECT_EQ(p.w, 1.0);
        ++model;
      }
    }
  EXPECT_GT(model, 200);
  EXPECT_GT(background, 300);
}

TEST(Reference, CheckerGivesBothRoughnessesAndThreadsAgree) {
  Render r;
  r.shading.roughnessMode = RoughnessMode::Checker;
  r.options.threads = 1;
  ImageRGBA checker = r.run();
  r.options.threads = 2;
  ImageRGBA checker2 = r.run();
  ASSERT_EQ(checker.rgba.size(), checker2.rgba.size());
  EXPECT_EQ(std::memcmp(checker.rgba.data(), checker2.rgba.data(), checker.rgba.size() * sizeof(float)), 0);
  r.shading.roughnessMode = RoughnessMode::Uniform;
  r.shading.uniformRoughness = r.shading.checkerA;
  ImageRGBA a = r.run();
  r.shading.uniformRoughness = r.shading.checkerB;
  ImageRGBA b = r.run();
  int na = 0, nb = 0;
  for (int y = 0; y < checker.height; ++y)
    for (int x = 0; x < checker.width; ++x) {
      dvec3 hit;
      if (!(r.sphereDisc(x, y, &hit) > 0.05)) continue;
      glm::dvec4 p = pixel(checker, x, y);
      bool isA = p == pixel(a, x, y), isB = p == pixel(b, x, y);
      EXPECT_TRUE(isA || isB) << x << " " << y;
      na += isA && !isB;
      nb += isB && !isA;
    }
  EXPECT_GT(na, 50);
  EXPECT_GT(nb, 50);
}

TEST(Reference, ProgressReachesOneOnTheCallingThread) {
  Render r;
  std::vector<double> seen;
  const std::thread::id caller = std::this_thread::get_id();
  r.options.progress = [&](double f) {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    seen.push_back(f);
  };
  r.run();
  ASSERT_FALSE(seen.empty());
  EXPECT_EQ(seen.back(), 1.0);
  for (size_t i = 1; i < seen.size(); ++i) EXPECT_LE(seen[i - 1], seen[i]);
}

TEST(Reference, MissesSeeTheBackgroundOrNothing) {
  Render r;
  for (Vertex& v : r.scene.primitives[0].vertices) v.position.y += 100.0f;  // out of view, camera unchanged
  updateBounds(r.scene);
  ImageRGBA im = r.run();
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      dvec3 eye, dir = r.rayDir(x, y, &eye);
      EXPECT_LT(relDiff(dvec3(pixel(im, x, y)), sampleLevel(r.env->levels[0], sh::dirToLatLong(dir))), 1e-6);
      EXPECT_EQ(pixel(im, x, y).w, 1.0);
    }
  r.shading.background = false;
  for (float c : r.run().rgba) EXPECT_EQ(c, 0.0f);
  // In view, without background: colour and alpha 0 off the model, alpha 1 on it.
  Render s;
  s.shading.background = false;
  im = s.run();
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      dvec3 hit;
      double disc = s.sphereDisc(x, y, &hit);
      if (disc < -0.05) {
        EXPECT_EQ(pixel(im, x, y), glm::dvec4(0.0));
      } else if (disc > 0.05) {
        EXPECT_EQ(pixel(im, x, y).w, 1.0);
      }
    }
}

// --background-roughness T: a miss is the kernel's expectation at T about its view ray (b = v, no normal),
// clamped as the estimators clamp; the model's pixels are as without it.
TEST(Reference, BlurredBackgroundIsTheKernelAboutTheViewRay) {
  Render r;
  r.options.width = 12, r.options.height = 9;
  const ImageRGBA sharp = r.run();
  r.shading.backgroundRoughness = 0.3f;
  r.shading.envRotationDeg = 40.0f;
  const ImageRGBA rotated = r.run();
  r.shading.envRotationDeg = 0.0f;
  const ImageRGBA im = r.run();
  int misses = 0, changed = 0;
  const glm::dvec2 rot = envRotationCosSin(40.0);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      dvec3 hit;
      const double disc = r.sphereDisc(x, y, &hit);
      if (disc > 0.05) {
        EXPECT_EQ(pixel(im, x, y), pixel(sharp, x, y));
        continue;
      }
      if (disc > -0.05) continue;
      dvec3 eye, dir = r.rayDir(x, y, &eye);
      const dvec3 want = kernelExpectation(*r.env, dir, double(0.3f), r.options.samplesPerTexel);
      EXPECT_LT(relDiff(dvec3(pixel(im, x, y)), want), 1e-5);
      EXPECT_EQ(pixel(im, x, y).w, 1.0);
      const dvec3 wantRotated =
          kernelExpectation(*r.env, sh::envFromWorld(dir, rot), double(0.3f), r.options.samplesPerTexel);
      EXPECT_LT(relDiff(dvec3(pixel(rotated, x, y)), wantRotated), 1e-5);
      changed += relDiff(dvec3(pixel(im, x, y)), dvec3(pixel(sharp, x, y))) > 1e-3;
      ++misses;
    }
  EXPECT_GT(misses, 10);
  EXPECT_GT(changed, misses / 2);    // the blur shows
  r.shading.luminanceClamp = 0.01f;  // every lookup capped: the background too
  const ImageRGBA clamped = r.run();
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      dvec3 hit;
      if (r.sphereDisc(x, y, &hit) > -0.05) continue;
      const glm::dvec3 c(pixel(clamped, x, y));
      EXPECT_LE(0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z, 0.01 * (1.0 + 1e-5));
    }
}

TEST(Reference, DoubleSidedBackFaceUsesTheFlippedNormal) {
  // A quad seen from behind: double-sided, it shades like the mirrored quad seen from the front;
  // single-sided, it is culled and the background shows.
  auto quad = [](bool reversed, bool doubleSided) {
    Scene s;
    Primitive p;
    for (glm::vec2 c : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)})
      p.vertices.push_back(Vertex{glm::vec3(c, 0.0f), glm::vec3(0, 0, reversed ? -1 : 1), c * 0.5f + 0.5f});
    p.indices = reversed ? std::vector<uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<uint32_t>{0, 1, 2, 0, 2, 3};
    p.hasUv = true;
    p.material = 0;
    s.materials.push_back(Material{.roughnessFactor = 0.4f, .doubleSided = doubleSided});
    s.primitives.push_back(p);
    updateBounds(s);
    return s;
  };
  Render r;
  r.shading.roughnessMode = RoughnessMode::Material;
  r.scene = quad(false, true);
  r.cam.yawDeg = 180.0;  // from -z: the quad's back
  ImageRGBA back = r.run();
  r.scene = quad(true, false);
  ImageRGBA front = r.run();
  r.scene = quad(false, false);
  ImageRGBA culled = r.run();
  r.shading.background = false;
  for (float c : r.run().rgba) EXPECT_EQ(c, 0.0f);
  int covered = 0;
  for (int y = 0; y < back.height; ++y)
    for (int x = 0; x < back.width; ++x) {
      EXPECT_LT(relDiff(dvec3(pixel(back, x, y)), dvec3(pixel(front, x, y))), 1e-5);
      covered += pixel(back, x, y) != pixel(culled, x, y);  // culled shows the background only
    }
  EXPECT_GT(covered, 300);
}

TEST(Reference, DISABLED_Timing) {
  // 320x180, the sphere filling about 40% of the frame, t = 0.25, 1024x512: the cost docs/reference.md quotes.
  Render r;
  r.env = &highContrastEnv();
  r.options.width = 320;
  r.options.height = 180;
  r.shading.uniformRoughness = 0.25f;
  auto t0 = std::chrono::steady_clock::now();
  ImageRGBA im = r.run();
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int model = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      dvec3 hit;
      model += r.sphereDisc(x, y, &hit) > 0;
    }
  long nodes = 0;
  kernelExpectationClamped(highContrastEnv(), testAxes()[0].d, 0.25, 2.0, 0.0, &nodes);
  printf("320x180 reference: %.2f s on %u threads, %d model pixels, %ld nodes per pixel (equator)\n", s,
         std::thread::hardware_concurrency(), model, nodes);
}

}  // namespace
}  // namespace diffenv
