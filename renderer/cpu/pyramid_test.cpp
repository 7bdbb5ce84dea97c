// pyramid_test.cpp — the pyramid on the CPU: the FFT build against direct summation, closed forms (first and
// second moments, the seam), grids, the levels a scene needs, range spacing, the atlas and the lookups.
#include "renderer/cpu/pyramid.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>

#include <gtest/gtest.h>

#include "renderer/core/result.h"
#include "renderer/cpu/reference.h"
#include "renderer/io/test_environment.h"

namespace diffenv {
namespace {
namespace sh = shading;
using glm::dvec3;

// Level 0 from a function of the texel centre's direction; mips built (lookups at a LOD need them).
Environment makeEnv(int w, int h, const std::function<dvec3(dvec3)>& f) {
  Environment env = environmentFrom(w, h, [&](dvec3 d, glm::dvec2) { return f(d); });
  buildMips(env);
  return env;
}

// A map with sharp detail everywhere: a checker of 8 x 4 texels, bright squares across the seam and at
// both poles, and a sun of 1e4 (the FFT's rounding is relative to a whole row).
Environment detailedEnv(int w, int h) {
  Environment env = makeEnv(w, h, [](dvec3) { return dvec3(0.0); });
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  EnvLevel& l = env.levels[0];
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float* p = &l.rgba[(size_t(y) * w + x) * 4];
      const bool odd = ((x / 8) + (y / 4)) & 1;
      p[0] = float(odd ? 0.8 : 0.1), p[1] = float(0.3 + 0.2 * u01(rng)), p[2] = float(odd ? 0.05 : 0.6);
      if (x < 3 || x >= w - 2 || y == 0 || y == h - 1) p[0] = p[1] = p[2] = 5.0f;
    }
  float* sun = &l.rgba[(size_t(h / 3) * w + w / 5) * 4];
  sun[0] = sun[1] = sun[2] = 1e4f;
  buildMips(env);
  return env;
}

double relErr(dvec3 a, dvec3 b) { return glm::length(a - b) / std::max(glm::length(b), 1e-12); }

TEST(Pyramid, GridFollowsTheConeAndDividesTheEnvironment) {
  PyramidQuality q;
  uint32_t previous = 1u << 30;
  for (double t : {0.02, 0.05, 0.1, 0.25, 0.5, 1.0}) {
    PyramidGrid g = pyramidGridFor(t, 1024, 512, q);
    EXPECT_EQ(1024u % g.width, 0u) << t;
    EXPECT_GE(g.width, std::min(1024.0, DE_TWO_PI * q.nodesPerCone / sh::coneHalfAngle(t) - 1e-9))
        << t;  // fine enough...
    EXPECT_TRUE(g.width == 1024u || g.width / 2 < DE_TWO_PI * q.nodesPerCone / sh::coneHalfAngle(t))
        << t;  // ...the coarsest
    EXPECT_EQ(g.height, (g.width + 1) / 2);
    EXPECT_LE(g.width, previous);
    previous = g.width;
  }
  // An odd width: the grid divides it (a shift of one node is a whole number of texels).
  PyramidGrid odd = pyramidGridFor(1.0, 1035, 517, q);
  EXPECT_EQ(1035u % odd.width, 0u);
  EXPECT_GE(odd.width, 48u);
}

TEST(Pyramid, FftBuildIsTheDirectSumAtEveryNode) {
  // Exactness: the convolution computes prefilterNode's sums, node for node, up to rounding. Even widths
  // (the symmetric DCT path) and an odd one (complex FFTs), a grid coarser than the map (the fold) and as
  // fine, rows near the poles.
  for (int w : {64, 60, 63}) {
    const Environment env = detailedEnv(w, w / 2);
    for (double t : {0.05, 0.3, 1.0}) {
      PyramidQuality q;
      PyramidGrid g = pyramidGridFor(t, w, w / 2, q);
      // Coarser grids than the map fold the spectrum (s = w / W texels per node): where a sun's energy is.
      const uint32_t coarse = w % 4 == 0 ? uint32_t(w / 4) : uint32_t(w / 3);
      for (PyramidGrid grid : {g, PyramidGrid{uint32_t(w), uint32_t(w / 2)}, PyramidGrid{coarse, (coarse + 1) / 2}}) {
        PyramidLevelData d = buildLevelCpu(env, t, grid, 1.0, 2);
        double worst = 0.0;
        for (uint32_t i = 0; i <= grid.height; i += std::max(1u, grid.height / 7))
          for (uint32_t j = 0; j < grid.width; j += std::max(1u, grid.width / 5)) {
            dvec3 direct = prefilterNodeCpu(env, glm::dvec2(double(j) / grid.width, double(i) / grid.height), t, 1.0);
            worst = std::max(worst, relErr(d.node(int(j), int(i)), direct));
          }
        std::printf("w %d t %.2f grid %ux%u: worst relative difference FFT vs direct %.2e\n", w, t, grid.width,
                    grid.height, worst);
        EXPECT_LT(worst, 2e-6) << "w " << w << " t " << t << " grid " << grid.width;  // float nodes
      }
    }
  }
}

TEST(PyramidSimd, BothPathsAgree) {
  // The AVX2 and baseline inner loops give the same bits (no FMA contraction in either), on odd and
  // even bin counts (the vector loops' remainders) and with accumulators already holding values.
  std::printf("AVX2 %s on this CPU, %s by the build\n", pyramid_simd::avx2Available() ? "available" : "not available",
              pyramid_simd::avx2Used() ? "used" : "not used");
  if (!pyramid_simd::avx2Available()) GTEST_SKIP() << "no AVX2 on this CPU: only the baseline path runs";
  EXPECT_TRUE(pyramid_simd::avx2Used());
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3e4, 3e4);
  for (int k : {1, 3, 4, 17, 64, 257, 1025}) {
    std::vector<double> L(size_t(6) * k), w(size_t(2) * k), acc0(size_t(6) * k);
    for (double& x : L) x = u(rng);
    for (double& x : w) x = u(rng) * 1e-5;
    for (double& x : acc0) x = u(rng);
    std::vector<double> a = acc0, b = acc0;
    pyramid_simd::macReal(false, a.data(), w.data(), L.data(), k);
    pyramid_simd::macReal(true, b.data(), w.data(), L.data(), k);
    EXPECT_EQ(a, b) << "macReal, k " << k;
    EXPECT_NE(a, acc0);
    a = acc0, b = acc0;
    pyramid_simd::macComplex(false, a.data(), w.data(), L.data(), k);
    pyramid_simd::macComplex(true, b.data(), w.data(), L.data(), k);
    EXPECT_EQ(a, b) << "macComplex, k " << k;
  }
}

TEST(Pyramid, SameLevelForAnyThreadCountAndSlicing) {
  // parallelFor hands the rows out in any order: the level is the same bits for 1 thread, 3 threads, and
  // a build in slices of no time at all (one item per step at most, on 2 threads).
  const Environment env = detailedEnv(64, 32);
  const PyramidGrid grid{32, 16};
  const PyramidLevelData one = buildLevelCpu(env, 0.3, grid, 1.0, 1);
  const PyramidLevelData three = buildLevelCpu(env, 0.3, grid, 1.0, 3);
  EXPECT_EQ(one.rgb, three.rgb);
  CpuLevelBuild b(makePyramidSpectra(env), 0.3, grid, 1.0);
  int steps = 0;
  while (!b.step(0.0, 2) && steps < 10000) {
    ++steps;
    if (steps % 7 == 0) b.step(1.0, 2);  // now and then a slice that builds something
  }
  EXPECT_GT(steps, 1);
  EXPECT_EQ(b.take().rgb, one.rgb);
}

// The kernel's closed forms: E[d] = (sin a / a) b and E[d d^T] = l_b b b^T + l_perp (I - b b^T) with
// l_b = 1/2 + sin 2a / (4a), l_perp = (1 - l_b) / 2 (BRIEF; docs/numerics.md).
double firstMoment(double t) {
  const double a = sh::coneHalfAngle(t);
  return std::sin(a) / a;
}
double alongAxis(double t) {
  const double a = sh::coneHalfAngle(t);
  return 0.5 + std::sin(2.0 * a) / (4.0 * a);
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[std::min(v.size() - 1, size_t(p * (v.size() - 1) + 0.5))];
}

TEST(Pyramid, NodesMatchTheClosedFormsOfTheFirstAndSecondMoments) {
  // L = 1 + 0.5 x (the seam's test environment): F = 1 + 0.5 (sin a / a) b.x at every node. And the
  // second moments (maps 1 + d_i d_j): E[(d.e)^2] for e along b and for both directions across it (the
  // node's meridian t1 and parallel t2), against l_b and l_perp: the blur's shape, which the old pyramid
  // had 35-40 % short across one direction at t = 0.1. The bilinear map itself is off the analytic
  // quadratic by ~h^2/4, so the tolerance is per cent, not rounding.
  for (double t : {0.1, 0.5, 1.0}) {
    const int w = t < 0.2 ? 512 : 256, h = w / 2;
    const Environment linear = makeEnv(w, h, [](dvec3 d) { return dvec3(1.0 + 0.5 * d.x, 1.0, 1.0); });
    const Environment diag = makeEnv(w, h, [](dvec3 d) { return dvec3(1.0) + d * d; });
    const Environment off =
        makeEnv(w, h, [](dvec3 d) { return dvec3(1.0 + d.x * d.y, 1.0 + d.x * d.z, 1.0 + d.y * d.z); });
    const PyramidGrid g = pyramidGridFor(t, w, h, PyramidQuality{});
    const PyramidLevelData a = buildLevelCpu(linear, t, g, 1.0, 2);
    const PyramidLevelData m2 = buildLevelCpu(diag, t, g, 1.0, 2), m3 = buildLevelCpu(off, t, g, 1.0, 2);
    const double m1 = firstMoment(t), lb = alongAxis(t), lp = 0.5 * (1.0 - lb);
    double worst1 = 0.0;
    std::vector<double> along, across1, across2;
    for (uint32_t i = 0; i <= g.height; ++i)
      for (uint32_t j = 0; j < g.width; ++j) {
        const sh::Frame f = sh::nodeFrame(glm::dvec2(double(j) / g.width, double(i) / g.height));
        worst1 = std::max(worst1, std::abs(a.node(int(j), int(i)).x - (1.0 + 0.5 * m1 * f.b.x)));
        const dvec3 d = m2.node(int(j), int(i)) - 1.0, o = m3.node(int(j), int(i)) - 1.0;
        const glm::dmat3 M(d.x, o.x, o.y, o.x, d.y, o.z, o.y, o.z, d.z);
        along.push_back(std::abs(glm::dot(f.b, M * f.b) / lb - 1.0));
        across1.push_back(std::abs(glm::dot(f.t1, M * f.t1) / lp - 1.0));
        across2.push_back(std::abs(glm::dot(f.t2, M * f.t2) / lp - 1.0));
      }
    std::printf(
        "t %.1f (%dx%d, grid %ux%u): first moment worst %.1e; second moment relative error, median / p95: "
        "along b %.2f / %.2f %%, across (meridian) %.2f / %.2f %%, across (parallel) %.2f / %.2f %%\n",
        t, w, h, g.width, g.height, worst1, 100 * percentile(along, 0.5), 100 * percentile(along, 0.95),
        100 * percentile(across1, 0.5), 100 * percentile(across1, 0.95), 100 * percentile(across2, 0.5),
        100 * percentile(across2, 0.95));
    EXPECT_LT(worst1, 2e-4) << t;
    for (const auto* v : {&along, &across1, &across2}) {
      EXPECT_LT(percentile(*v, 0.5), 0.02) << t;
      EXPECT_LT(percentile(*v, 0.95), 0.05) << t;
    }
  }
}

TEST(Pyramid, LookupsAreSeamlessAndMatchTheClosedFormBetweenNodes) {
  // The CPU mirror of lookups.glsl at t = 1 and 0.1 in the 1 + 0.5 x map: on the seam (u = 0 / 1), next to
  // it and anywhere, the bilinear lookup of the level is within its interpolation error of the closed form.
  const Environment env = makeEnv(256, 128, [](dvec3 d) { return dvec3(1.0 + 0.5 * d.x, 1.0, 1.0); });
  for (double t : {1.0, 0.1}) {
    PyramidGrid g = pyramidGridFor(t, 256, 128, PyramidQuality{});
    CpuPyramid p(env, {buildLevelCpu(env, t, g, 1.0, 2)});
    ASSERT_EQ(p.levels(), 2u);
    sh::LookupContext lc = cpuLookupContext(env, &p);
    sh::ScopedLookup scope(lc);
    double seam = 0.0, elsewhere = 0.0;
    for (int i = 0; i <= 200; ++i) {
      const double v = 0.02 + 0.96 * i / 200.0;
      for (double u : {0.0, 1e-7, 0.5 / g.width, 1.0 - 1e-7, 1.0 - 0.5 / g.width, 0.3, 0.77}) {
        const dvec3 axis = sh::latLongToDir(glm::dvec2(u, v));
        const double want = 1.0 + 0.5 * firstMoment(t) * axis.x;
        const double e = std::abs(sh::pyramidLookup(axis, t).x - want);
        (u < 0.01 || u > 0.99 ? seam : elsewhere) = std::max(u < 0.01 || u > 0.99 ? seam : elsewhere, e);
      }
    }
    std::printf("t %.1f: worst error at the seam %.2e, elsewhere %.2e\n", t, seam, elsewhere);
    EXPECT_LT(seam, 1e-3);
    EXPECT_LT(seam, 2.0 * elsewhere + 1e-5);
  }
}

TEST(Pyramid, LevelsTheSceneNeeds) {
  ShadingSettings s;
  RoughnessSummary none;
  s.roughnessMode = RoughnessMode::Uniform;
  s.uniformRoughness = 0.25f;
  EXPECT_EQ(pyramidNeeds(none, s).values, std::vector<double>{double(0.25f)});
  s.uniformRoughness = 0.0f;
  EXPECT_TRUE(pyramidNeeds(none, s).values.empty());  // the mirror: one environment lookup, no level
  s.roughnessMode = RoughnessMode::Checker;
  s.checkerA = 0.0f;
  s.checkerB = 0.6f;
  EXPECT_EQ(pyramidNeeds(none, s).values, std::vector<double>{double(0.6f)});
  s.checkerA = 0.6f;
  EXPECT_EQ(pyramidNeeds(none, s).values.size(), 1u);
  s.checkerA = 0.2f;
  EXPECT_EQ(pyramidNeeds(none, s).values.size(), 2u);

  Scene scene = makeSphereScene(8, 4);
  scene.materials.assign(1, Material{});
  scene.materials[0].roughnessFactor = 0.5f;
  scene.primitives[0].material = 0;
  Primitive p2 = scene.primitives[0];
  p2.material = -1;  // the default material: roughness 1
  scene.primitives.push_back(p2);
  Primitive p3 = scene.primitives[0];
  Material textured;
  textured.roughnessFactor = 0.8f;
  textured.roughnessTexture = 0;
  scene.materials.push_back(textured);
  Texture tex;
  tex.width = 2;
  tex.height = 1;
  tex.texels = {51, 204};  // 0.2 .. 0.8 of the factor
  scene.textures.push_back(tex);
  p3.material = 1;
  scene.primitives.push_back(p3);
  RoughnessSummary sum = summarizeRoughness(scene);
  s.roughnessMode = RoughnessMode::Material;
  PyramidNeeds n = pyramidNeeds(sum, s);
  EXPECT_EQ(n.values, (std::vector<double>{0.5, 1.0}));
  EXPECT_NEAR(n.textured.lo, 0.8 * 0.2, 1e-6);
  EXPECT_NEAR(n.textured.hi, 0.8 * 0.8, 1e-6);
  ASSERT_EQ(n.textured.values.size(), 2u);
  EXPECT_DOUBLE_EQ(n.textured.values[0].second, 0.5);
}

// A blurred background is the kernel at its roughness: its level too, only while the background is drawn.
TEST(Pyramid, LevelOfTheBlurredBackground) {
  RoughnessSummary none;
  ShadingSettings s;
  s.roughnessMode = RoughnessMode::Uniform;
  s.uniformRoughness = 0.25f;
  s.backgroundRoughness = 0.5f;
  EXPECT_EQ(pyramidNeeds(none, s).values, (std::vector<double>{double(0.25f), 0.5}));
  s.backgroundRoughness = 0.25f;  // the model's level serves it
  EXPECT_EQ(pyramidNeeds(none, s).values, std::vector<double>{double(0.25f)});
  s.backgroundRoughness = 0.5f;
  s.background = false;
  EXPECT_EQ(pyramidNeeds(none, s).values, std::vector<double>{double(0.25f)});
  s.background = true;
  s.backgroundRoughness = 0.0f;  // sharp: the environment itself
  EXPECT_EQ(pyramidNeeds(none, s).values, std::vector<double>{double(0.25f)});
}

// A distribution of t: `n` values evenly over [lo, hi], or all but 10 % of the texels at `peak`.
RoughnessDistribution spread(double lo, double hi, int n, double peak = -1.0) {
  RoughnessDistribution d;
  d.lo = lo;
  d.hi = hi;
  for (int i = 0; i < n; ++i) {
    const double t = lo + (hi - lo) * i / (n - 1);
    d.values.push_back({t, (peak < 0.0 ? 1.0 : 0.1) / n});
  }
  if (peak >= 0.0) d.values.push_back({peak, 0.9});
  std::sort(d.values.begin(), d.values.end());
  return d;
}

TEST(Pyramid, TexturedLevelsAreSpacedByTheirError) {
  // Between neighbouring levels the interpolation error, measured independently here (other axes, the
  // direct quadrature), stays near the tolerance; a tighter tolerance needs more levels; a distribution
  // peaked at one value needs fewer than an even one, with a level near the peak.
  const Environment env = makeBuiltinEnvironment(256);
  PyramidQuality q;
  q.tolerance = 4e-3;
  const std::vector<double> levels = levelsForDistribution(env, spread(0.15, 0.6, 46), q, 32, 2);
  ASSERT_GE(levels.size(), 3u);
  EXPECT_FLOAT_EQ(float(levels.front()), 0.15f);
  EXPECT_FLOAT_EQ(float(levels.back()), 0.6f);
  q.tolerance = 1.5e-3;
  const std::vector<double> finer = levelsForDistribution(env, spread(0.15, 0.6, 46), q, 32, 2);
  q.tolerance = 4e-3;
  const std::vector<double> peaked = levelsForDistribution(env, spread(0.15, 0.6, 46, 0.33), q, 32, 2);
  std::printf(
      "levels for t in [0.15, 0.6]: %zu at tolerance 4e-3, %zu at 1.5e-3, %zu with 90 %% of the texels at 0.33\n",
      levels.size(), finer.size(), peaked.size());
  EXPECT_GT(finer.size(), levels.size());
  EXPECT_LT(peaked.size(), levels.size());
  double nearest = 1.0;
  for (double t : peaked) nearest = std::min(nearest, std::abs(t - 0.33));
  EXPECT_LT(nearest, 0.02);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst = 0.0;
  for (size_t k = 0; k + 1 < levels.size(); ++k) {
    const double t = 0.5 * (levels[k] + levels[k + 1]);
    const double w = sh::pyramidWeight(t, levels[k], levels[k + 1]);
    double e2 = 0.0;
    const int n = 64;
    for (int i = 0; i < n; ++i) {
      const glm::dvec2 uv = sh::dirToLatLong(glm::normalize(dvec3(g(rng), g(rng), g(rng))));
      const dvec3 a = prefilterNodeCpu(env, uv, levels[k], 1.0), b = prefilterNodeCpu(env, uv, levels[k + 1], 1.0);
      const dvec3 d = sh::displayColor(a * (1.0 - w) + b * w, 1.0, DE_TONEMAP_ACES) -
                      sh::displayColor(prefilterNodeCpu(env, uv, t, 1.0), 1.0, DE_TONEMAP_ACES);
      e2 += glm::dot(d, d) / 3.0;
    }
    worst = std::max(worst, std::sqrt(e2 / n));
  }
  std::printf("worst midpoint RMS between neighbours %.2e (tolerance 4e-3, at most 3x that anywhere)\n", worst);
  EXPECT_LT(worst, 3.5 * 4e-3);
  // From 0: level 0 (the environment) is the lower end, no level at t = 0.
  const std::vector<double> fromZero = levelsForDistribution(env, spread(0.0, 0.3, 31), q, 16, 2);
  ASSERT_FALSE(fromZero.empty());
  EXPECT_GT(fromZero.front(), 0.0);
}

TEST(Pyramid, AtlasPacksWithoutOverlap) {
  std::vector<AtlasRect> sizes = {environmentRectSize(1024, 512), levelRectSize({256, 128}), levelRectSize({64, 32}),
                                  levelRectSize({512, 256}), levelRectSize({64, 32})};
  AtlasLayout a = packAtlas(sizes);
  for (size_t i = 0; i < sizes.size(); ++i) {
    EXPECT_EQ(a.rects[i].width, sizes[i].width);
    EXPECT_LE(a.rects[i].x + a.rects[i].width, a.width);
    EXPECT_LE(a.rects[i].y + a.rects[i].height, a.height);
    for (size_t k = 0; k < i; ++k) {
      const AtlasRect &p = a.rects[i], &o = a.rects[k];
      const bool apart = p.x + p.width <= o.x || o.x + o.width <= p.x || p.y + p.height <= o.y || o.y + o.height <= p.y;
      EXPECT_TRUE(apart) << i << " overlaps " << k;
    }
  }
}

TEST(Pyramid, AtlasOfManyLevelsStaysSquareEnough) {
  // The levels of every t of a 1024x512 map: several as wide as the map, many small ones. One shelf per
  // wide level would make the atlas ten times taller than wide; a wider one fits a device's 8192.
  std::vector<AtlasRect> sizes = {environmentRectSize(1024, 512)};
  for (int i = 0; i < 8; ++i) sizes.push_back(levelRectSize({1024, 512}));
  for (int i = 0; i < 12; ++i) sizes.push_back(levelRectSize({uint32_t(256 >> (i % 3)), uint32_t(128 >> (i % 3))}));
  uint32_t column = 0;  // one shelf per wide level
  for (size_t i = 0; i < 9; ++i) column += sizes[i].height;
  const AtlasLayout fit = packAtlas(sizes, 4096);
  EXPECT_LE(fit.width, 4096u);
  EXPECT_LE(fit.height, 4096u);
  EXPECT_LT(std::max(fit.width, fit.height), column * 2 / 3);
  for (size_t i = 0; i < sizes.size(); ++i)
    for (size_t k = 0; k < i; ++k) {
      const AtlasRect &p = fit.rects[i], &o = fit.rects[k];
      EXPECT_TRUE(p.x + p.width <= o.x || o.x + o.width <= p.x || p.y + p.height <= o.y || o.y + o.height <= p.y);
    }
}

TEST(Pyramid, QualityFlag) {
  PyramidQuality q = parsePyramidQuality("nodes=20,density=2,tolerance=0.001,build=cpu");
  EXPECT_EQ(q.nodesPerCone, 20.0);
  EXPECT_EQ(q.density, 2.0);
  EXPECT_EQ(q.tolerance, 0.001);
  EXPECT_EQ(q.builder, PyramidBuilder::Cpu);
  EXPECT_EQ(parsePyramidQuality(describePyramidQuality(q)).builder, PyramidBuilder::Cpu);
  for (const char* bad : {"nodes", "nodes=abc", "nodes=1", "speed=3", "build=fast", "density=100", "32,96,8"})
    EXPECT_THROW(parsePyramidQuality(bad), InputError) << bad;
}

}  // namespace
}  // namespace diffenv
