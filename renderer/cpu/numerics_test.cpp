// numerics_test.cpp — the CPU side of the hard numerical cases (docs/numerics.md): the frame at every axis,
// back-facing normals, the degenerate cone axis, t -> 0 and t = 1, the horizon, poles and the u wrap,
// sanitising, camera matrices at extreme distances, the running mean's rounding over 10 000 frames, and
// normal-mapped normals (facing away, degenerate tangents, non-finite inputs).
// The GPU side (the same cases rendered with lavapipe against a CPU mirror) is tests/stability/.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "renderer/core/camera.h"
#include "renderer/core/scene.h"
#include "renderer/core/shading.h"
#include "renderer/cpu/bvh.h"
#include "renderer/cpu/reference.h"
#include "renderer/io/environment.h"
#include "renderer/io/gltf_loader.h"

namespace diffenv {
namespace {

namespace sh = shading;

const glm::dvec2 kNoRotation(1.0, 0.0);  // shadeDiffused's envRot: the environment as stored
using glm::dvec2;
using glm::dvec3;

dvec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    dvec3 v(g(rng), g(rng), g(rng));
    if (glm::length(v) > 1e-6) return glm::normalize(v);
  }
}

bool finite(dvec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Worst deviation from an orthonormal right-handed frame.
double frameError(const sh::Frame& f) {
  double e = 0.0;
  for (dvec3 a : {f.t1, f.t2, f.b}) e = std::max(e, std::abs(glm::length(a) - 1.0));
  e = std::max({e, std::abs(glm::dot(f.t1, f.t2)), std::abs(glm::dot(f.t1, f.b)), std::abs(glm::dot(f.t2, f.b))});
  return std::max(e, std::abs(glm::dot(glm::cross(f.t1, f.t2), f.b) - 1.0));
}

// frameFromAxis of kernel.glsl evaluated in float, as the GPU does (same expression order).
struct FrameF {
  glm::vec3 t1, t2, b;
};
FrameF frameFromAxisFloat(glm::vec3 b) {
  float s = b.z >= 0.0f ? 1.0f : -1.0f;
  float a = -1.0f / (s + b.z);
  float c = b.x * b.y * a;
  return {glm::vec3(1.0f + s * b.x * b.x * a, s * c, -s * b.x), glm::vec3(c, s + b.y * b.y * a, -b.y), b};
}

// ---- the orthonormal frame (Duff et al. 2017) -------------------------------------------------------------

TEST(Numerics, FrameOrthonormalAtEveryAxisAndNearTheSwitch) {
  std::vector<dvec3> axes = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  // Near the sign switch at b.z = 0 (both sides), near b.z = -1 (where a naive -1/(1 + b.z) divides by 0),
  // and tilted off every axis by 1e-300 .. 1e-4.
  for (double e : {1e-300, 1e-30, 1e-16, 1e-8, 1e-4}) {
    axes.push_back(glm::normalize(dvec3(1, 1, e)));
    axes.push_back(glm::normalize(dvec3(1, -1, -e)));
    axes.push_back(glm::normalize(dvec3(e, e, -1)));
    axes.push_back(glm::normalize(dvec3(-e, 0, 1)));
    axes.push_back(glm::normalize(dvec3(0, 1, e)));
    axes.push_back(glm::normalize(dvec3(0, -1, -e)));
  }
  double worstD = 0.0, worstF = 0.0;
  for (dvec3 b : axes) {
    const sh::Frame f = sh::frameFromAxis(b);
    ASSERT_TRUE(finite(f.t1) && finite(f.t2)) << b.x << " " << b.y << " " << b.z;
    worstD = std::max(worstD, frameError(f));
    const FrameF g = frameFromAxisFloat(glm::vec3(b));
    sh::Frame gd{dvec3(g.t1), dvec3(g.t2), dvec3(g.b)};
    worstF = std::max(worstF, frameError(gd));
  }
  std::mt19937 rng(7);
  for (int i = 0; i < 100000; ++i) {
    const dvec3 b = randomUnit(rng);
    worstD = std::max(worstD, frameError(sh::frameFromAxis(b)));
    const FrameF g = frameFromAxisFloat(glm::vec3(b));
    worstF = std::max(worstF, frameError(sh::Frame{dvec3(g.t1), dvec3(g.t2), dvec3(g.b)}));
  }
  std::printf("frame: worst orthonormality error %.2e in double, %.2e in float\n", worstD, worstF);
  EXPECT_LT(worstD, 1e-15);
  EXPECT_LT(worstF, 1e-6);  // a few float ulps: the frame stays orthonormal on the GPU too
}

TEST(Numerics, FrameSwitchRotatesTheFrameButKeepsTheAxis) {
  // Either side of b.z = 0 the two branches give different (both valid) tangents: the kernel is symmetric
  // about b, so only which samples a pixel draws changes, never their distribution.
  const dvec3 bp = glm::normalize(dvec3(0.6, 0.8, 1e-12)), bm = glm::normalize(dvec3(0.6, 0.8, -1e-12));
  const sh::Frame fp = sh::frameFromAxis(bp), fm = sh::frameFromAxis(bm);
  EXPECT_LT(glm::length(fp.b - fm.b), 1e-11);
  EXPECT_LT(frameError(fp), 1e-15);
  EXPECT_LT(frameError(fm), 1e-15);
  EXPECT_GT(glm::length(fp.t1 - fm.t1), 0.1);  // a real jump of the tangents
}

// ---- back-facing shading normals and the cone axis ---------------------------------------------------------

TEST(Numerics, FaceViewerEdgeCases) {
  const double eps = 1e-3;
  const dvec3 v = glm::normalize(dvec3(0.2, -0.3, -1.0));
  const dvec3 p = glm::normalize(glm::cross(v, dvec3(0, 1, 0)));  // perpendicular to v
  // n.v from -1 (facing the eye) through the threshold -eps to +1 (facing straight away: n = v).
  for (double nv : {-1.0, -0.5, -0.0011, -1e-3 - 1e-12, -1e-3, -1e-3 + 1e-12, -1e-9, 0.0, 1e-9, 0.5, 0.999999, 1.0}) {
    const dvec3 n = nv * v + std::sqrt(std::max(0.0, 1.0 - nv * nv)) * p;
    const dvec3 ns = sh::faceViewer(n, v);
    ASSERT_TRUE(finite(ns)) << nv;
    EXPECT_NEAR(glm::length(ns), 1.0, 1e-12) << nv;
    // Bent normals land on n.v = -eps / sqrt(1 + eps^2 - (n.v)^2): -eps to within eps^3 / 2.
    EXPECT_LE(glm::dot(ns, v), -eps * (1.0 - 1e-6)) << nv;
    const dvec3 r = sh::reflectRay(v, ns);
    EXPECT_GE(glm::dot(r, ns), eps * (1.0 - 1e-6)) << nv;  // r leaves the surface
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      const dvec3 b = t * ns + (1.0 - t) * r;
      EXPECT_GE(glm::dot(b, b), 0.5 - 1e-12) << nv << " " << t;  // |b|^2 >= t^2 + (1-t)^2: never near 0
    }
  }
  // Continuous at the threshold: the bent normal just past -eps equals the kept one.
  auto at = [&](double nv) { return sh::faceViewer(nv * v + std::sqrt(1.0 - nv * nv) * p, v); };
  EXPECT_LT(glm::length(at(-eps - 1e-9) - at(-eps + 1e-9)), 1e-8);
  // Facing straight away (n = v): the bent normal is -v, the continuous limit; near it the map is
  // ill-conditioned by 1/eps: a 1e-7 change of n moves it by at most ~1e-4.
  EXPECT_LT(glm::length(sh::faceViewer(v, v) + v), 1e-12);
  double worst = 0.0;
  std::mt19937 rng(3);
  for (int i = 0; i < 10000; ++i) {
    const dvec3 n = glm::normalize(v + 1e-3 * randomUnit(rng));
    const dvec3 m = glm::normalize(n + 1e-7 * randomUnit(rng));
    worst = std::max(worst, glm::length(sh::faceViewer(n, v) - sh::faceViewer(m, v)));
  }
  std::printf("faceViewer: a 1e-7 change of a normal 1e-3 from v moves the bent normal by <= %.2e\n", worst);
  EXPECT_LT(worst, 2e-4);
}

TEST(Numerics, ConeAxisNeverDegenerates) {
  // Raw (not viewer-facing) inputs: r = -n at t = 1/2 is the only zero of b; the fallback is n.
  const dvec3 n(0, 1, 0);
  const dvec3 b = sh::coneAxis(n, -n, 0.5);
  EXPECT_EQ(b, n);
  for (double e : {1e-300, 1e-12, 1e-7, 1e-6}) {  // r within e of -n, t = 1/2: |b| ~ e/2
    const dvec3 r = glm::normalize(-n + dvec3(e, 0, 0));
    const dvec3 c = sh::coneAxis(n, r, 0.5);
    EXPECT_TRUE(finite(c)) << e;
    EXPECT_NEAR(glm::length(c), 1.0, 1e-9) << e;
  }
  // Every (n, v, t) after faceViewer: |b| = 1 to rounding, and t = 1 gives b = n exactly.
  std::mt19937 rng(9);
  for (int i = 0; i < 100000; ++i) {
    const dvec3 nn = randomUnit(rng), v = randomUnit(rng);
    const dvec3 ns = sh::faceViewer(nn, v), r = sh::reflectRay(v, ns);
    const double t = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    const dvec3 bb = sh::coneAxis(ns, r, t);
    ASSERT_NEAR(glm::length(bb), 1.0, 1e-12);
    ASSERT_LT(glm::length(sh::coneAxis(ns, r, 1.0) - ns), 1e-15);  // t = 1: the normal (renormalised)
    ASSERT_LT(glm::length(sh::coneAxis(ns, r, 0.0) - r), 4e-15);   // t = 0: the mirror direction
  }
}

// ---- roughness 0, tiny, 1 --------------------------------------------------------------------------------

const Environment& testEnv() {
  static const Environment e = makeBuiltinEnvironment(256);
  return e;
}

dvec3 envLookupCb(const void* user, dvec3 dir, double lod) {
  return sampleEnvironment(*static_cast<const Environment*>(user), sh::dirToLatLong(dir), lod);
}

double relDiff(dvec3 a, dvec3 b) { return glm::length(a - b) / std::max(glm::length(b), 1e-30); }

TEST(Numerics, TinyRoughnessConvergesToTheMirrorContinuously) {
  const Environment& env = testEnv();
  const dvec3 axis = glm::normalize(dvec3(0.3, 0.2, -0.9));
  const dvec3 mirror = sampleLevel(env.levels[0], sh::dirToLatLong(axis));
  // The kernel's exact expectation: |I(t) - L(b)| shrinks in proportion to t (the cone's radius).
  double previous = 1e300;
  for (double t : {1e-2, 1e-3, 1e-4, 1e-5, 1e-7}) {
    const double d = relDiff(kernelExpectation(env, axis, t, 2.0), mirror);
    std::printf("t = %g: |I(t) - mirror| / |mirror| = %.2e (%.3g t^2)\n", t, d, d / (t * t));
    EXPECT_LE(d, previous);
    EXPECT_LE(d, 5.0 * t * t + 1e-14);  // second order: the kernel is symmetric about b
    previous = d;
  }
  // Every estimator, same samples, in double: within t of the mirror lookup, down to where the cone's
  // arithmetic underflows (the filtered estimator's pdf 0 must mean level 0, not the coarsest level).
  sh::LookupContext lc;
  lc.env = envLookupCb;
  lc.user = &env;
  sh::ScopedLookup scoped(lc);
  const double w = env.levels[0].width, h = env.levels[0].height;
  const dvec3 n = glm::normalize(dvec3(0.1, 0.3, 1.0)), v = glm::normalize(dvec3(-0.2, 0.0, -1.0));
  const dvec3 ns = sh::faceViewer(n, v);
  const dvec3 m0 = sh::shadeDiffused(n, v, 0.0, DE_METHOD_PAPER, 5u, 0u, 16u, 0.0, w, h, kNoRotation);
  EXPECT_EQ(m0, sampleEnvironment(env, sh::dirToLatLong(sh::reflectRay(v, ns)), 0.0));
  for (uint32_t method : {DE_METHOD_PAPER, DE_METHOD_STRATIFIED, DE_METHOD_FILTERED})
    for (double t : {1e-4, 1e-7, 1e-30, 1e-300, 1e-320, 5e-324})
      for (uint32_t frame : {0u, 3u, 1000u})
        for (uint32_t pixel = 0; pixel < 16; ++pixel) {
          const dvec3 c = sh::shadeDiffused(n, v, t, method, pixel, frame, 16u, 0.0, w, h, kNoRotation);
          ASSERT_TRUE(finite(c));
          EXPECT_LE(relDiff(c, m0), 50.0 * t + 1e-12) << "method " << method << " t " << t << " frame " << frame;
        }
}

TEST(Numerics, RoughnessOneIsTheHemisphereAroundN) {
  std::mt19937 rng(4);
  double lowest = 1.0, widest = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const dvec3 n0 = randomUnit(rng), v = randomUnit(rng);
    const dvec3 ns = sh::faceViewer(n0, v), r = sh::reflectRay(v, ns);
    const dvec3 b = sh::coneAxis(ns, r, 1.0);
    ASSERT_LT(glm::length(b - ns), 1e-15);  // t = 1: the axis is the normal, whatever the view
    const sh::Frame f = sh::frameFromAxis(b);
    for (uint32_t k = 0; k < 64; ++k) {
      const dvec3 d = sh::sampleKernel(f, 1.0, sh::randIndependent(uint32_t(i), 0u, k));
      lowest = std::min(lowest, glm::dot(d, ns));
      widest = std::max(widest, std::acos(std::clamp(glm::dot(d, ns), -1.0, 1.0)));
    }
  }
  EXPECT_DOUBLE_EQ(sh::coneHalfAngle(1.0), 0.5 * DE_PI);
  EXPECT_GE(lowest, -1e-15);              // never below the tangent plane
  EXPECT_GT(widest, 0.5 * DE_PI - 0.05);  // and reaching it
  // Just below 1 is continuous with 1: the expectation moves by O(1 - t).
  const Environment& env = testEnv();
  const dvec3 nrm = glm::normalize(dvec3(0.2, 0.7, -0.4));
  const dvec3 i1 = kernelExpectation(env, nrm, 1.0, 1.0);
  for (double t : {0.999, 0.9999}) {
    const double d = relDiff(kernelExpectation(env, nrm, t, 1.0), i1);
    std::printf("t = %g vs 1: %.2e\n", t, d);
    EXPECT_LT(d, 3.0 * (1.0 - t) + 1e-4);
  }
}

// ---- samples below the horizon: the rule is "kept" (no occlusion, like the paper) ----------------------------

TEST(Numerics, BelowHorizonPartIsSmallAndBounded) {
  // With a viewer-facing normal, r is in the upper hemisphere; the cone about b = t n + (1 - t) r of
  // half-angle t pi/2 dips below the tangent plane by at most max over (theta_r, t) of
  // beta + t pi/2 - pi/2, beta the angle of b from n: 4.08 degrees, at grazing view and t = 0.239.
  double worstDip = 0.0, worstT = 0.0, worstMass = 0.0;
  for (int it = 1; it < 1000; ++it) {
    const double t = it / 1000.0;
    for (int ir = 0; ir <= 200; ++ir) {
      const double thetaR = 0.5 * DE_PI * ir / 200.0;
      const dvec3 n(0, 0, 1), r(std::sin(thetaR), 0, std::cos(thetaR));
      const dvec3 b = sh::coneAxis(n, r, t);
      const double beta = std::acos(std::clamp(b.z, -1.0, 1.0));
      const double dip = beta + sh::coneHalfAngle(t) - 0.5 * DE_PI;
      if (dip > worstDip) worstDip = dip, worstT = t;
    }
  }
  // Kernel mass below the horizon at the worst grazing case (theta_r = 90 degrees), midpoint rule.
  for (double t : {1e-3, 0.01, 0.05, 0.1, 0.2, 0.239, 0.3, 0.45}) {
    const dvec3 n(0, 0, 1), r(1, 0, 0);
    const sh::Frame f = sh::frameFromAxis(sh::coneAxis(n, r, t));
    const int na = 400, nt = 800;
    double below = 0.0;
    for (int i = 0; i < na; ++i)
      for (int j = 0; j < nt; ++j) {
        const double a = sh::coneHalfAngle(t) * (i + 0.5) / na, th = DE_TWO_PI * (j + 0.5) / nt;
        below += glm::dot(sh::frameToWorld(f, std::sin(a), std::cos(a), th), n) < 0.0;
      }
    worstMass = std::max(worstMass, below / (double(na) * nt));
    std::printf("grazing, t = %.3f: %.3f%% of the kernel below the horizon\n", t, 100.0 * below / (double(na) * nt));
  }
  std::printf("deepest dip below the horizon: %.3f degrees at t = %.3f; mass <= %.3f%%\n", glm::degrees(worstDip),
              worstT, 100.0 * worstMass);
  EXPECT_NEAR(glm::degrees(worstDip), 4.08, 0.02);
  EXPECT_NEAR(worstT, 0.239, 0.002);
  EXPECT_LT(worstMass, 0.08);
}

// ---- poles and the u wrap ----------------------------------------------------------------------------------

TEST(Numerics, PolesAndWrapAreSeamless) {
  const Environment& env = testEnv();
  // Exact poles: atan(0, 0) is never evaluated; u = 1/2, v = 0 / 1; near-pole directions stay finite.
  for (double s : {1.0, -1.0}) {
    const dvec2 uv = sh::dirToLatLong(dvec3(0.0, s, 0.0));
    EXPECT_EQ(uv.x, 0.5);
    EXPECT_EQ(uv.y, s > 0 ? 0.0 : 1.0);
    EXPECT_EQ(sh::dirToLatLong(dvec3(-0.0, s, -0.0)).x, 0.5);
    for (double e : {5e-324, 1e-300, 1e-150, 1e-8}) {
      const dvec2 q = sh::dirToLatLong(glm::normalize(dvec3(e, s, -e)));
      EXPECT_TRUE(std::isfinite(q.x) && std::isfinite(q.y)) << e;
      EXPECT_NEAR(q.y, s > 0 ? 0.0 : 1.0, 1e-8) << e;
    }
  }
  // At a pole every u reads the same clamped row: the pole lookup is that row's bilinear value at u = 1/2,
  // and a direction 1e-12 away differs from it only by the row's own variation along u.
  for (int level = 0; level < int(env.levels.size()); ++level) {
    const EnvLevel& L = env.levels[level];
    for (double u : {0.0, 0.25, 0.5, 0.999})
      EXPECT_TRUE(finite(sampleLevel(L, dvec2(u, 0.0))) && finite(sampleLevel(L, dvec2(u, 1.0))));
    // Across the wrap u = 1 - e | e at every level and v: continuous, and u = 0 is u = 1 exactly.
    double worst = 0.0;
    for (double v : {0.0, 0.1, 0.5, 0.77, 1.0}) {
      EXPECT_EQ(sampleLevel(L, dvec2(0.0, v)), sampleLevel(L, dvec2(1.0, v))) << level;
      const double e = 1e-9;
      const dvec3 a = sampleLevel(L, dvec2(1.0 - e, v)), b = sampleLevel(L, dvec2(e, v));
      worst = std::max(worst, relDiff(a, b));
    }
    EXPECT_LT(worst, 1e-5) << "level " << level;
  }
  // Trilinear lookups across the wrap at fractional levels, and the filtered LOD at the poles: finite,
  // bounded by the sin(polar) floor of 1e-4 (at most 6.6 levels above the equator's).
  for (double lod : {0.0, 0.5, 3.25, 7.9, 100.0})
    EXPECT_LT(
        relDiff(sampleEnvironment(env, dvec2(1.0 - 1e-12, 0.3), lod), sampleEnvironment(env, dvec2(1e-12, 0.3), lod)),
        1e-6);
  const double w = env.levels[0].width, h = env.levels[0].height;
  const double equator = sh::filteredLod(1.0, 64.0, dvec3(1, 0, 0), w, h);
  for (double s : {1.0, -1.0}) {
    const double pole = sh::filteredLod(1.0, 64.0, dvec3(0, s, 0), w, h);
    EXPECT_TRUE(std::isfinite(pole));
    EXPECT_NEAR(pole - equator, 0.5 * std::log2(1e4), 1e-9);
  }
  // A NaN direction (never produced by the kernel) reads black on the CPU instead of an undefined conversion.
  EXPECT_EQ(sampleLevel(env.levels[0], dvec2(std::nan(""), 0.5)), dvec3(0.0));
  EXPECT_EQ(sampleEnvironment(env, dvec2(0.5, std::nan("")), 2.0), dvec3(0.0));
}

// ---- sanitising ------------------------------------------------------------------------------------------

TEST(Numerics, HardEnvironmentIsSanitisedAtLoad) {
  Result<Environment> r = loadEnvironment(DIFFENV_TEST_DATA_DIR "/hard/nan-inf-negative.exr");
  ASSERT_TRUE(r) << r.error();
  const Environment& env = *r;
  EXPECT_EQ(env.report.nanTexels, 1);
  EXPECT_EQ(env.report.infTexels, 1);
  EXPECT_EQ(env.report.negativeTexels, 1);
  EXPECT_GE(env.report.maxValue, 3e4f);  // the sun survives: 6e4 (or kMaxRadiance for the +Inf texel)
  EXPECT_LE(env.report.maxValue, kMaxRadiance);
  for (const EnvLevel& L : env.levels)
    for (float x : L.rgba) {
      ASSERT_TRUE(std::isfinite(x));
      ASSERT_GE(x, 0.0f);
      ASSERT_LE(x, kMaxRadiance);
    }
  // Every kind of bad value, and what it becomes.
  EnvLevel L;
  L.width = 8;
  L.height = 1;
  const float inf = std::numeric_limits<float>::infinity();
  L.rgba = {std::nanf(""), 1, 1, 1, inf,   1, 1, 1, -inf, 1, 1, 1, -1e-30f, 1, 1, 1,
            -0.0f,         1, 1, 1, 1e30f, 1, 1, 1, 6e4f, 1, 1, 1, 1e-40f,  1, 1, 1};
  SanitizeReport rep;
  sanitizeLevel(L, rep);
  const float want[8] = {0.0f, kMaxRadiance, 0.0f, 0.0f, 0.0f, kMaxRadiance, 6e4f, 1e-40f};
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(L.rgba[4 * i], want[i]) << i;
    EXPECT_FALSE(std::signbit(L.rgba[4 * i])) << i;  // -0 becomes +0
  }
  EXPECT_EQ(rep.nanTexels, 1);
  EXPECT_EQ(rep.infTexels, 2);
  EXPECT_EQ(rep.negativeTexels, 1);
  EXPECT_EQ(rep.clampedTexels, 1);
}

TEST(Numerics, LuminanceClampBoundsEverySample) {
  for (double lum : {1e-3, 1.0, 10.0, 6e4}) {
    const dvec3 c = sh::clampLuminance(dvec3(kMaxRadiance, 3.0, 0.0), lum);
    EXPECT_LE(0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z, lum * (1.0 + 1e-12));
    EXPECT_NEAR(c.x / c.y, kMaxRadiance / 3.0, 1e-6);  // hue kept
  }
  EXPECT_EQ(sh::clampLuminance(dvec3(0.0), 10.0), dvec3(0.0));  // black stays black, no 0/0
  EXPECT_EQ(sh::clampLuminance(dvec3(5.0), 0.0), dvec3(5.0));   // 0: off
}

// ---- camera ----------------------------------------------------------------------------------------------

bool finiteMat(const glm::mat4& m) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return false;
  return true;
}

// The view ray of background.frag in float, as the GPU computes it: its angle (radians) to the same formula
// in double on the same float matrix (the CPU reference's ray: the GPU's arithmetic error), and to the
// exact ray of the orbit camera (adds the rounding of the matrices to float).
struct RayError {
  double vsDouble = 0.0, vsExact = 0.0;
};
double angle(dvec3 a, dvec3 b) {  // atan2, not acos: exact near 0
  a = glm::normalize(a), b = glm::normalize(b);
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}
RayError backgroundRayError(const OrbitCamera& cam, const CameraMatrices& m, int w, int h, double x, double y) {
  const glm::vec2 ndc(float(x / w * 2.0 - 1.0), float(y / h * 2.0 - 1.0));
  const glm::vec4 nearP = m.invViewProj * glm::vec4(ndc, 0.0f, 1.0f), farP = m.invViewProj * glm::vec4(ndc, 1.0f, 1.0f);
  const glm::vec3 dir = glm::normalize(glm::vec3(farP) / farP.w - glm::vec3(nearP) / nearP.w);
  const glm::dmat4 inv(m.invViewProj);
  const glm::dvec4 nearD = inv * glm::dvec4(dvec2(ndc), 0.0, 1.0), farD = inv * glm::dvec4(dvec2(ndc), 1.0, 1.0);
  const dvec3 dirD = dvec3(farD) / farD.w - dvec3(nearD) / nearD.w;
  const double aspect = (w > 0 && h > 0) ? double(w) / h : 1.0, tanY = std::tan(glm::radians(cam.fovYDeg) * 0.5);
  const dvec3 view(double(ndc.x) * tanY * aspect, -double(ndc.y) * tanY, -1.0);
  glm::dmat4 rot(1.0);
  rot = glm::rotate(rot, glm::radians(std::clamp(cam.pitchDeg, -90.0, 90.0)), dvec3(1, 0, 0));
  rot = glm::rotate(rot, -glm::radians(cam.yawDeg), dvec3(0, 1, 0));
  return {angle(dvec3(dir), dirD), angle(dvec3(dir), glm::transpose(glm::dmat3(rot)) * view)};
}

TEST(Numerics, CameraMatricesFiniteEverywhere) {
  RayError worst;
  for (double dist : {1e-9, 1e-3, 1.0, 1e3, 1e6, 1e9, 0.0, -5.0, std::numeric_limits<double>::infinity(), std::nan("")})
    for (double pitch : {-90.0, -89.999, 0.0, 15.0, 89.999, 90.0, 1e9, std::nan("")})
      for (double yaw : {0.0, 30.0, 180.0, -720.0})
        for (glm::ivec2 size :
             {glm::ivec2(0, 0), glm::ivec2(0, 100), glm::ivec2(1, 1), glm::ivec2(160, 120), glm::ivec2(16384, 1)})
          for (double radius : {1.0, 1e-30, 1e30}) {
            OrbitCamera cam;
            cam.yawDeg = yaw;
            cam.pitchDeg = pitch;
            cam.distance = dist;
            cam.radius = radius;
            const CameraMatrices m = cameraMatrices(cam, size.x, size.y);
            ASSERT_TRUE(finiteMat(m.view) && finiteMat(m.proj) && finiteMat(m.viewProj) && finiteMat(m.invViewProj))
                << dist << " " << pitch << " " << yaw << " " << size.x << "x" << size.y << " r " << radius;
            ASSERT_TRUE(std::isfinite(m.eye.x) && std::isfinite(m.eye.y) && std::isfinite(m.eye.z));
            if (!std::isfinite(pitch) || std::abs(pitch) > 90.0 || size.x == 0 || size.y == 0 || radius != 1.0)
              continue;
            for (glm::dvec2 p : {glm::dvec2(0.5, 0.5), glm::dvec2(size.x * 0.5, size.y * 0.5),
                                 glm::dvec2(size.x - 0.5, size.y - 0.5)}) {
              const RayError e = backgroundRayError(cam, m, size.x, size.y, p.x, p.y);
              worst.vsDouble = std::max(worst.vsDouble, e.vsDouble);
              worst.vsExact = std::max(worst.vsExact, e.vsExact);
              // GPU vs CPU: float rounding only. Against the ideal camera: the float matrices' rounding,
              // largest where near/far is 1e-6 (the eye 1e-3 radii from the centre): 1/300 of a texel of
              // a 1024-wide map.
              EXPECT_LT(e.vsDouble, 1e-6) << "distance " << dist << " pitch " << pitch << " yaw " << yaw;
              EXPECT_LT(e.vsExact, 5e-5) << "distance " << dist << " pitch " << pitch << " yaw " << yaw;
            }
          }
  std::printf("background ray in float: worst angle to the double ray %.2e rad, to the exact camera ray %.2e rad\n",
              worst.vsDouble, worst.vsExact);
}

TEST(Numerics, CameraAtThePolesHasNoFlip) {
  // Pitch +-90 looks straight down/up; just below it the image turns smoothly (no look-at singularity).
  OrbitCamera a, b;
  a.pitchDeg = 90.0;
  b.pitchDeg = 89.9999;
  const CameraMatrices ma = cameraMatrices(a, 64, 64), mb = cameraMatrices(b, 64, 64);
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(ma.view[c][r], mb.view[c][r], 1e-5 * (1.0 + std::abs(ma.view[c][r])));
}

// ---- the running mean ------------------------------------------------------------------------------------

// One blend of the colour attachment: dst = src * w + dst * (1 - w), w = 1/(k + 1) from the blend
// constants, every product and the sum rounded to float (fused: src * w + (dst * (1 - w)) in one rounding).
float blend(float dst, float src, float w, bool fused) {
  const float oneMinus = 1.0f - w;
  if (fused) return std::fma(src, w, dst * oneMinus);
  const float a = src * w, b = dst * oneMinus;
  return a + b;
}

// Half-float storage of the same blend (a hypothetical RGBA16F target): the blend in float, stored in half.
float toHalf(float x) {
  // Round to nearest even at 11 significant bits (normal range; the values here are 0.1 .. 1e4).
  int e;
  const float m = std::frexp(x, &e);
  return std::ldexp(std::nearbyint(std::ldexp(m, 11)), e - 11);
}

TEST(Numerics, RunningMeanDoesNotDriftOver10000Frames) {
  const int K = 10000;
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uni(0.0, 2.0);
  struct Stream {
    const char* name;
    std::vector<double> v;
  };
  std::vector<Stream> streams(4);
  streams[0].name = "constant 0.7";
  streams[1].name = "uniform 0..2";
  streams[2].name = "one 6e4 firefly in 1";
  streams[3].name = "sun 3e4 at 1% rate";
  for (int k = 0; k < K; ++k) {
    streams[0].v.push_back(0.7);
    streams[1].v.push_back(float(uni(rng)));
    streams[2].v.push_back(k == 17 ? 6e4 : 1.0);
    streams[3].v.push_back(uni(rng) < 0.02 ? 3e4 : float(uni(rng)));
  }
  for (const Stream& s : streams) {
    double exact = 0.0;
    for (double x : s.v) exact += x;
    exact /= K;
    double worst[2] = {0.0, 0.0}, finalErr[2] = {0.0, 0.0}, halfErr = 0.0;
    for (int fused = 0; fused < 2; ++fused) {
      float dst = 0.0f, half = 0.0f;
      double mean = 0.0;
      for (int k = 0; k < K; ++k) {
        const float w = 1.0f / float(k + 1);  // the host's blend constant
        const float src = float(s.v[k]);
        dst = blend(dst, src, w, fused);
        half = toHalf(blend(half, toHalf(src), w, fused));
        mean += (s.v[k] - mean) / (k + 1);  // double running mean, for the error along the way
        worst[fused] = std::max(worst[fused], std::abs(dst - mean) / std::max(mean, 1e-30));
      }
      finalErr[fused] = std::abs(dst - exact) / exact;
      if (!fused) halfErr = std::abs(half - exact) / exact;
    }
    std::printf(
        "running mean of %-22s float32: final %.1e, worst on the way %.1e (fused %.1e / %.1e); "
        "half target: %.1e\n",
        s.name, finalErr[0], worst[0], finalErr[1], worst[1], halfErr);
    EXPECT_LT(finalErr[0], 2e-5) << s.name;  // ~ sqrt(K) float ulps, not K: no drift
    EXPECT_LT(finalErr[1], 2e-5) << s.name;
    EXPECT_LT(worst[0], 3e-5) << s.name;
  }
  // A half-float target would freeze: past k ~ 2^11 a new sample moves the mean by less than half an ulp.
  float half = 0.0f;
  for (int k = 0; k < K; ++k) half = toHalf(blend(half, k < K / 2 ? 1.0f : 2.0f, 1.0f / float(k + 1), false));
  std::printf("half target, 5000 frames of 1 then 5000 of 2: %.4f (exact 1.5)\n", half);
  EXPECT_GT(std::abs(half - 1.5f), 0.1f);  // why the target is RGBA32F
}

// ---- geometry --------------------------------------------------------------------------------------------

TEST(Numerics, BuiltinSphereIsWatertightAtSeamAndPoles) {
  const int segments = 128, rings = 64;
  const Scene s = makeSphereScene(segments, rings);
  const Primitive& p = s.primitives[0];
  for (int j = 0; j <= rings; ++j) {
    const glm::vec3 a = p.vertices[size_t(j) * (segments + 1)].position,
                    b = p.vertices[size_t(j) * (segments + 1) + segments].position;
    EXPECT_EQ(a, b) << "seam, ring " << j;  // the duplicated column sits exactly on the first
    if (j == 0 || j == rings) {
      for (int i = 0; i <= segments; ++i) EXPECT_EQ(p.vertices[size_t(j) * (segments + 1) + i].position, a) << "pole";
    }
  }
  // Rays through x = 0 (the seam's plane) and through both poles all hit, in the reference's ray tracer.
  const Bvh bvh(s);
  for (int k = -9; k <= 9; ++k) {
    const double y = k / 10.0;
    RayQuery q{dvec3(0.0, y, 5.0), dvec3(0.0, 0.0, -1.0), 0.0, 100.0, true};
    EXPECT_TRUE(bvh.closestHit(q).hit()) << "seam at y " << y;
  }
  for (double sy : {1.0, -1.0}) {
    RayQuery q{dvec3(0.0, 5.0 * sy, 0.0), dvec3(0.0, -sy, 0.0), 0.0, 100.0, true};
    EXPECT_TRUE(bvh.closestHit(q).hit()) << "pole " << sy;
  }
}

TEST(Numerics, NanTransformIsSkippedWithAWarning) {
  Result<Scene> r = loadGltf(DIFFENV_TEST_DATA_DIR "/hard/nan-transform.gltf");
  ASSERT_TRUE(r) << r.error();
  EXPECT_FALSE(r->warnings.empty());
  for (const Primitive& p : r->primitives)
    for (const Vertex& v : p.vertices) {
      ASSERT_TRUE(std::isfinite(v.position.x) && std::isfinite(v.position.y) && std::isfinite(v.position.z));
      ASSERT_NEAR(glm::length(v.normal), 1.0f, 1e-5f);
    }
  const OrbitCamera cam = defaultCamera(*r);
  const CameraMatrices m = cameraMatrices(cam, 64, 64);
  EXPECT_TRUE(finiteMat(m.viewProj) && finiteMat(m.invViewProj));
}

// Normal maps (docs/numerics.md, "Normal maps"): for any frame and texel, finite inputs give a unit normal,
// and non-finite or degenerate ones give the interpolated normal itself; perturbNormal is continuous in the
// texel away from m = 0 and in the tangent away from the 1e-3 rad threshold.
TEST(Numerics, NormalMapsNeverProduceNaN) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  long fallbacks = 0;
  for (int i = 0; i < 200000; ++i) {
    const dvec3 n = randomUnit(rng);
    glm::dvec4 t(randomUnit(rng) * (u(rng) < 0.01 ? 1e-30 : 1.0), u(rng) < 0.5 ? -1.0 : 1.0);
    dvec3 texel(u(rng), u(rng), u(rng));
    double scale = u(rng) * 4.0 - 2.0;
    switch (i % 16) {  // one case in two with something broken
      case 0: t.x = nan; break;
      case 1: t = glm::dvec4(inf, 0, 0, 1); break;
      case 2: t = glm::dvec4(n, 1.0); break;
      case 3: t = glm::dvec4(0.0); break;
      case 4: texel = dvec3(0.5); break;
      case 5: texel.y = nan; break;
      case 6: scale = nan; break;
      case 7: t.w = nan; break;
      default: break;
    }
    const dvec3 p = sh::perturbNormal(n, t, texel, scale);
    ASSERT_TRUE(finite(p)) << i;
    ASSERT_NEAR(glm::length(p), 1.0, 1e-12) << i;
    fallbacks += p == n;
  }
  std::printf("normal maps: 200000 random frames and texels, %ld fall back to n\n", fallbacks);
  EXPECT_GT(fallbacks, 200000 / 16 * 5);  // at least the broken cases 0-6 (case 7: w NaN counts as +1)
  // Continuity: a 1e-7 change of the texel or the tangent moves the result by O(1e-7) (|m| ~ 1, frame well away
  // from the threshold).
  double worst = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const dvec3 n = randomUnit(rng);
    const dvec3 tt = glm::normalize(glm::cross(n, randomUnit(rng)));
    const glm::dvec4 t(tt, 1.0);
    const dvec3 texel(0.5 + 0.4 * (u(rng) - 0.5), 0.5 + 0.4 * (u(rng) - 0.5), 0.75 + 0.25 * u(rng));
    const dvec3 a = sh::perturbNormal(n, t, texel, 1.0);
    const dvec3 b = sh::perturbNormal(n, t, texel + dvec3(1e-7, -1e-7, 1e-7), 1.0);
    const dvec3 c = sh::perturbNormal(n, t + glm::dvec4(1e-7 * randomUnit(rng), 0.0), texel, 1.0);
    worst = std::max({worst, glm::distance(a, b), glm::distance(a, c)});
  }
  std::printf("normal maps: a 1e-7 change of texel or tangent moves n by at most %.2e\n", worst);
  EXPECT_LT(worst, 1e-6);
}

// A mapped normal that faces away from the viewer (a steep map at a grazing view): faceViewer bends it back,
// so r leaves the shading surface and the cone axis is well defined, as for interpolated normals.
TEST(Numerics, NormalMappedNormalsFacingAway) {
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  long away = 0;
  for (int i = 0; i < 100000; ++i) {
    const dvec3 n(0, 0, 1);
    const glm::dvec4 t(1, 0, 0, 1);
    // A view 1 .. 30 degrees above the surface, a map tilting the normal by up to 80 degrees (scale 6).
    const double elev = glm::radians(1.0 + 29.0 * u(rng)), az = 2.0 * DE_PI * u(rng);
    const dvec3 v = -dvec3(std::cos(elev) * std::cos(az), std::cos(elev) * std::sin(az), std::sin(elev));
    const dvec3 m = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, 0.2 + 0.8 * u(rng)));
    const dvec3 ns = sh::perturbNormal(n, t, (m + 1.0) * 0.5, 6.0);
    away += glm::dot(ns, v) > 0.0;
    const dvec3 f = sh::faceViewer(ns, v);
    ASSERT_LE(glm::dot(f, v), -1e-3 * (1.0 - 1e-6)) << i;  // bent to n.v = -eps to within eps^3 / 2
    const dvec3 r = sh::reflectRay(v, f);
    ASSERT_GE(glm::dot(r, f), 1e-3 * (1.0 - 1e-6)) << i;
    for (double tr : {0.0, 0.5, 1.0}) ASSERT_NEAR(glm::length(sh::coneAxis(f, r, tr)), 1.0, 1e-12);
  }
  std::printf("normal maps: %ld of 100000 steep mapped normals face away from the viewer\n", away);
  EXPECT_GT(away, 10000);  // the case occurs often here (the test could fail)
}

}  // namespace
}  // namespace diffenv
