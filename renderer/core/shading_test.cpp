// shading_test.cpp — the shared kernel math (compiled from kernel.glsl): reflection, axis, frame, sampler density,
// the environment rotation, the tone curves against their specifications.
#include "renderer/core/shading.h"

#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/core/settings.h"

namespace diffenv::shading {
namespace {

vec3 randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g;
  for (;;) {
    vec3 v(g(rng), g(rng), g(rng));
    double l = glm::length(v);
    if (l > 1e-6) return v / l;
  }
}

TEST(Shading, ReflectionIsMirror) {
  std::mt19937 rng(3);
  for (int i = 0; i < 1000; ++i) {
    vec3 n = randomUnit(rng), v = randomUnit(rng);
    vec3 r = reflectRay(v, n);
    EXPECT_NEAR(glm::length(r), 1.0, 1e-12);
    EXPECT_NEAR(dot(r, n), -dot(v, n), 1e-12);                                // normal component flips
    EXPECT_NEAR(glm::length(glm::cross(r - v, n)), 0.0, 1e-12);               // r - v lies along n
    EXPECT_NEAR(glm::length(r + v - 2.0 * (v - dot(v, n) * n)), 0.0, 1e-12);  // tangential part kept
  }
  // Head-on view: straight back.
  vec3 r = reflectRay(vec3(0, 0, -1), vec3(0, 0, 1));
  EXPECT_NEAR(r.z, 1.0, 1e-15);
}

TEST(Shading, ConeAxisInterpolatesNormalAndMirror) {
  vec3 n(0, 1, 0), r = glm::normalize(vec3(1, 1, 0));
  EXPECT_NEAR(glm::length(coneAxis(n, r, 0.0) - r), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(coneAxis(n, r, 1.0) - n), 0.0, 1e-15);
  vec3 b = coneAxis(n, r, 0.5);
  EXPECT_NEAR(glm::length(b - glm::normalize(0.5 * n + 0.5 * r)), 0.0, 1e-15);
  // Degenerate: r = -n at t = 1/2 falls back to n, never NaN.
  vec3 d = coneAxis(n, -n, 0.5);
  EXPECT_TRUE(std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.z));
  EXPECT_NEAR(glm::length(d - n), 0.0, 1e-15);
}

void expectOrthonormal(const Frame& f, double tol) {
  EXPECT_NEAR(glm::length(f.t1), 1.0, tol);
  EXPECT_NEAR(glm::length(f.t2), 1.0, tol);
  EXPECT_NEAR(glm::length(f.b), 1.0, tol);
  EXPECT_NEAR(dot(f.t1, f.t2), 0.0, tol);
  EXPECT_NEAR(dot(f.t1, f.b), 0.0, tol);
  EXPECT_NEAR(dot(f.t2, f.b), 0.0, tol);
  EXPECT_NEAR(dot(glm::cross(f.t1, f.t2), f.b), 1.0, tol);  // right-handed
}

TEST(Shading, FrameOrthonormalEverywhere) {
  std::mt19937 rng(5);
  for (int i = 0; i < 10000; ++i) expectOrthonormal(frameFromAxis(randomUnit(rng)), 1e-12);
  // Every coordinate axis and the sign switch at b.z = 0, where a naive frame breaks.
  const vec3 axes[] = {{1, 0, 0},
                       {-1, 0, 0},
                       {0, 1, 0},
                       {0, -1, 0},
                       {0, 0, 1},
                       {0, 0, -1},
                       glm::normalize(vec3(1, 1, 1e-17)),
                       glm::normalize(vec3(0, 1e-9, -1))};
  for (vec3 a : axes) expectOrthonormal(frameFromAxis(a), 1e-12);
}

TEST(Shading, SamplesStayInsideTheCone) {
  Frame f = frameFromAxis(glm::normalize(vec3(0.3, 0.5, -0.8)));
  for (double t : {1e-7, 1e-4, 0.1, 0.5, 0.999, 1.0}) {
    for (uint i = 0; i < 2000; ++i) {
      vec3 d = sampleKernel(f, t, randIndependent(17u, 0u, i));
      EXPECT_NEAR(glm::length(d), 1.0, 1e-12);
      double alpha = std::atan2(glm::length(glm::cross(d, f.b)), dot(d, f.b));
      EXPECT_LE(alpha, coneHalfAngle(t) * (1 + 1e-9) + 1e-15);
    }
  }
}

// Chi-square test of the sampler against its stated density: the cone cut into cells of equal
// probability under pdf = 1/(pi^2 t sin alpha), i.e. equal steps in alpha and theta.
double chiSquare(double t, bool stratified, int nSamples, int nAlpha, int nTheta) {
  vec3 axis = glm::normalize(vec3(-0.2, 0.9, 0.4));
  Frame f = frameFromAxis(axis);
  std::vector<int> counts(size_t(nAlpha) * nTheta, 0);
  for (int i = 0; i < nSamples; ++i) {
    vec2 u = stratified ? randStratified(99u, uint(i)) : randIndependent(99u, uint(i) / 64u, uint(i) % 64u);
    vec3 d = sampleKernel(f, t, u);
    double alpha = std::acos(std::clamp(dot(d, f.b), -1.0, 1.0));
    double theta = std::atan2(dot(d, f.t2), dot(d, f.t1));
    if (theta < 0) theta += DE_TWO_PI;
    int ia = std::min(nAlpha - 1, int(alpha / coneHalfAngle(t) * nAlpha));
    int it = std::min(nTheta - 1, int(theta / DE_TWO_PI * nTheta));
    counts[size_t(ia) * nTheta + it]++;
  }
  // Cell probability from integrating the stated pdf over the cell's solid angle:
  // int pdf dOmega = int int 1/(pi^2 t sin a) sin a da dtheta = (da)(dtheta)/(pi^2 t), equal for all.
  double expected = double(nSamples) / counts.size();
  double chi2 = 0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  return chi2;
}

TEST(Shading, SamplerMatchesItsDensity) {
  // 10 x 16 cells: 159 degrees of freedom; the 99.9% quantile of chi-square(159) is about 222.
  for (double t : {0.05, 0.4, 1.0}) {
    EXPECT_LT(chiSquare(t, false, 160000, 10, 16), 222.0) << "independent, t=" << t;
    EXPECT_LT(chiSquare(t, true, 160000, 10, 16), 222.0) << "stratified, t=" << t;
  }
}

TEST(Shading, SamplerDensityTestCanFail) {
  // The same statistic on a deliberately wrong sampler (uniform in cos alpha) must blow up.
  vec3 axis(0, 0, 1);
  Frame f = frameFromAxis(axis);
  double t = 0.8;
  const int nA = 10, nT = 16, n = 160000;
  std::vector<int> counts(nA * nT, 0);
  for (int i = 0; i < n; ++i) {
    vec2 u = randIndependent(7u, 0u, uint(i));
    double cosMax = std::cos(coneHalfAngle(t));
    double ca = 1.0 - u.y * (1.0 - cosMax);
    vec3 d = frameToWorld(f, std::sqrt(1 - ca * ca), ca, DE_TWO_PI * u.x);
    double alpha = std::acos(std::clamp(dot(d, f.b), -1.0, 1.0));
    int ia = std::min(nA - 1, int(alpha / coneHalfAngle(t) * nA));
    int it = std::min(nT - 1, int(u.x * nT));
    counts[ia * nT + it]++;
  }
  double expected = double(n) / counts.size(), chi2 = 0;
  for (int c : counts) chi2 += (c - expected) * (c - expected) / expected;
  EXPECT_GT(chi2, 1000.0);
}

TEST(Shading, PdfIntegratesToOne) {
  // Midpoint rule of pdf over the cone in (alpha, theta) with the solid-angle Jacobian sin(alpha).
  for (double t : {0.01, 0.3, 1.0}) {
    const int n = 4000;
    double h = coneHalfAngle(t) / n, sum = 0;
    for (int i = 0; i < n; ++i) {
      double a = (i + 0.5) * h;
      sum += kernelPdf(t, a) * std::sin(a) * h * DE_TWO_PI;
    }
    EXPECT_NEAR(sum, 1.0, 1e-9) << t;
  }
}

TEST(Shading, LatLongRoundTripAndPoles) {
  std::mt19937 rng(11);
  for (int i = 0; i < 1000; ++i) {
    vec3 d = randomUnit(rng);
    vec3 back = latLongToDir(dirToLatLong(d));
    EXPECT_NEAR(glm::length(back - d), 0.0, 1e-12);
  }
  vec2 up = dirToLatLong(vec3(0, 1, 0)), down = dirToLatLong(vec3(0, -1, 0));
  EXPECT_TRUE(std::isfinite(up.x) && std::isfinite(down.x));
  EXPECT_NEAR(up.y, 0.0, 1e-15);
  EXPECT_NEAR(down.y, 1.0, 1e-15);
  EXPECT_NEAR(dirToLatLong(vec3(0, 0, -1)).x, 0.5, 1e-15);
}

TEST(Shading, FaceViewerBendsOnlyBackFacingNormals) {
  vec3 v = glm::normalize(vec3(0, -0.2, -1));
  vec3 front = glm::normalize(vec3(0, 0.3, 1));
  EXPECT_EQ(faceViewer(front, v), front);
  vec3 back = glm::normalize(vec3(0, 1, -0.3));
  vec3 bent = faceViewer(back, v);
  EXPECT_NEAR(glm::length(bent), 1.0, 1e-12);
  EXPECT_LT(dot(bent, v), 0.0);
  vec3 r = reflectRay(v, bent);
  EXPECT_GE(dot(r, bent), 0.0);  // reflection leaves the surface
}

TEST(Shading, StratifiedPointsAreStratified) {
  // The first 16 points of any pixel's sequence put one point in each 4 x 4 cell.
  for (uint pixel : {0u, 1u, 12345u}) {
    std::vector<int> cells(16, 0);
    for (uint i = 0; i < 16; ++i) {
      vec2 u = randStratified(pixel, i);
      cells[int(u.x * 4) * 4 + int(u.y * 4)]++;
    }
    for (int c : cells) EXPECT_EQ(c, 1) << "pixel " << pixel;
  }
}

// envFromWorld with envRotationCosSin(rho) is R_y(-rho): a rotation (lengths and angles kept), +Y fixed,
// exact at quarter turns, and it moves the map's u by +rho / 360 (so the map turns by +rho).
TEST(Shading, EnvironmentRotationIsRyOfMinusRho) {
  EXPECT_EQ(envRotationCosSin(90.0), vec2(0.0, 1.0));
  EXPECT_EQ(envRotationCosSin(-270.0), vec2(0.0, 1.0));
  EXPECT_EQ(envRotationCosSin(180.0), vec2(-1.0, 0.0));
  EXPECT_EQ(envRotationCosSin(720.0), vec2(1.0, 0.0));
  EXPECT_EQ(envRotationCosSin(std::nan("")), vec2(1.0, 0.0));
  EXPECT_DOUBLE_EQ(wrapDegrees(540.0), 180.0);
  EXPECT_DOUBLE_EQ(wrapDegrees(-180.0), 180.0);
  EXPECT_DOUBLE_EQ(wrapDegrees(-190.0), 170.0);
  std::mt19937 rng(11);
  for (double deg : {37.0, -123.0, 90.0, 1e5 + 0.25}) {
    const vec2 rot = envRotationCosSin(deg);
    const dmat3 ry = glm::dmat3(glm::rotate(glm::dmat4(1.0), glm::radians(-wrapDegrees(deg)), vec3(0, 1, 0)));
    for (int i = 0; i < 100; ++i) {
      const vec3 d = randomUnit(rng);
      EXPECT_NEAR(glm::length(envFromWorld(d, rot) - ry * d), 0.0, 1e-12) << deg;
    }
    const vec3 d = glm::normalize(vec3(0.3, 0.2, -0.9));
    double du = dirToLatLong(envFromWorld(d, rot)).x - dirToLatLong(d).x - wrapDegrees(deg) / 360.0;
    du -= std::round(du);
    EXPECT_NEAR(du, 0.0, 1e-12) << deg;
  }
  EXPECT_EQ(envFromWorld(vec3(0.0, 1.0, 0.0), envRotationCosSin(37.0)), vec3(0.0, 1.0, 0.0));
}

// A rotated shading point in a rotated environment shades as the unrotated one (every estimator: the
// rotation is taken out once, before reflection, axis and samples).
TEST(Shading, RotatingEverythingTogetherChangesNothing) {
  const vec3 n = glm::normalize(vec3(0.2, 0.5, 0.8)), v = glm::normalize(vec3(-0.1, -0.3, -1.0));
  const vec2 rot = envRotationCosSin(-64.0);
  // World = R_y(+rho) of the map frame: R_y(-rho) = envFromWorld, so R_y(+rho) is envFromWorld(., (c, -s)).
  const vec2 inv(rot.x, -rot.y);
  // A smooth map with no symmetry about +Y, and a pyramid of three levels that are that map too.
  struct Smooth final : PyramidAccess {
    static vec3 at(vec3 d, real k) { return vec3(std::exp(3.0 * d.x), 1.0 + d.z, 0.5 + 0.5 * d.y + k); }
    uint levels() const override { return 3u; }
    real levelT(uint k) const override { return 0.5 * k; }
    vec4 grid(uint) const override { return vec4(64.0, 32.0, 0.0, 0.0); }
    vec3 sample(vec2 uv, uint k) const override { return at(latLongToDir(uv), k); }
    vec3 node(uint k, int j, int i) const override { return at(latLongToDir(vec2(j / 64.0, i / 32.0)), k); }
  } pyramid;
  LookupContext ctx;
  ctx.env = [](const void*, vec3 d, real lod) { return Smooth::at(d, lod); };
  ctx.pyramid = &pyramid;
  const ScopedLookup scope(ctx);
  for (uint method : {DE_METHOD_PAPER, DE_METHOD_STRATIFIED, DE_METHOD_FILTERED, DE_METHOD_PREFILTERED})
    for (double t : {0.0, 0.3, 1.0}) {
      const vec3 a = shadeDiffused(n, v, t, method, 7u, 2u, 8u, 0.0, 64.0, 32.0, vec2(1.0, 0.0));
      const vec3 b =
          shadeDiffused(envFromWorld(n, inv), envFromWorld(v, inv), t, method, 7u, 2u, 8u, 0.0, 64.0, 32.0, rot);
      EXPECT_NEAR(glm::length(a - b), 0.0, 1e-9 * (1.0 + glm::length(a))) << method << " t " << t;
    }
}

// Khronos PBR Neutral against its specification (KhronosGroup/ToneMapping, PBR_Neutral/README.md): the
// values below evaluate the spec's formulas by hand (F90 = 0.04, Ks = 0.76, Kd = 0.15), e.g. grey 1:
// p = 0.96, pn = 1 - 0.24^2 / 0.44 = 0.8690909; pure red: f = 0, pn = 1 - 0.0576 / 0.48 = 0.88,
// g = 1 / (0.15 * 0.12 + 1), green and blue pn (1 - g) = 0.01556.
TEST(Shading, PbrNeutralMatchesItsSpecification) {
  struct Case {
    vec3 in, out;
  } cases[] = {
      {vec3(0.18), vec3(0.14)},                                    // inside [0.08, 0.8]: c - F90, base colours kept
      {vec3(0.5, 0.2, 0.08), vec3(0.46, 0.16, 0.04)},              // the same with x = 2 F90 exactly
      {vec3(0.5, 0.2, 0.05), vec3(0.465625, 0.165625, 0.015625)},  // x < 2 F90: f = x - x^2 / 0.16
      {vec3(1.0), vec3(0.8690909090909)},
      {vec3(4.0), vec3(0.9832558)},
      {vec3(100.0), vec3(0.9994213)},
      {vec3(1.0, 0.0, 0.0), vec3(0.88, 0.0155599, 0.0155599)},
      {vec3(2.0, 0.8, 0.2), vec3(0.96, 0.448909, 0.193363)},
      {vec3(0.0), vec3(0.0)},
  };
  for (const Case& c : cases)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(tonemap(c.in, DE_TONEMAP_NEUTRAL)[k], c.out[k], 2e-6) << c.in.x << "," << c.in.y << "," << c.in.z;
  // Monotone in grey, below 1, continuous at the compression start (p = Ks) and at x = 2 F90.
  double last = -1.0;
  for (double x = 0.0; x < 1e4; x = x * 1.05 + 1e-4) {
    const double y = tonemap(vec3(x), DE_TONEMAP_NEUTRAL).x;
    EXPECT_GT(y, last);
    EXPECT_LT(y, 1.0);
    last = y;
  }
  EXPECT_NEAR(tonemap(vec3(0.8 - 1e-12), DE_TONEMAP_NEUTRAL).x, tonemap(vec3(0.8 + 1e-12), DE_TONEMAP_NEUTRAL).x, 1e-9);
}

// AgX as three.js's AgXToneMapping (r162 on; Filament's AgxToneMapper, Blender's AgX Base matrices,
// Wrensch's contrast polynomial). Reference values: that pipeline evaluated in double with three.js's own
// constants (its sRGB -> Rec.2020 matrix rounded to 4 digits, which kernel.glsl replaces by the exact
// inverse of BT.2407's matrix: differences below 2e-4).
TEST(Shading, AgxMatchesThreeJs) {
  struct Case {
    vec3 in, out;
  } cases[] = {
      {vec3(0.18), vec3(0.214549, 0.214502, 0.214499)},  // middle grey: 10/16.5 of the log range
      {vec3(1.0), vec3(0.590229, 0.590136, 0.590102)},
      {vec3(4.0), vec3(0.861016, 0.860910, 0.860839)},
      {vec3(100.0), vec3(0.996978, 0.996879, 0.996779)},
      {vec3(1.0, 0.0, 0.0), vec3(0.723276, 0.105847, 0.066736)},
      {vec3(0.0, 1.0, 0.0), vec3(0.234997, 0.584542, 0.130356)},
      {vec3(0.0, 0.0, 1.0), vec3(0.034013, 0.135471, 0.730010)},
      {vec3(2.0, 0.8, 0.2), vec3(0.784855, 0.541094, 0.338014)},
      {vec3(0.0), vec3(0.0)},
  };
  for (const Case& c : cases)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(tonemap(c.in, DE_TONEMAP_AGX)[k], c.out[k], 5e-4) << c.in.x << "," << c.in.y << "," << c.in.z;
  // The two matrices kernel.glsl states as inverses are: of BT.2407's Rec.2020 -> Rec.709, and of
  // Filament's AgXOutsetMatrixInv.
  const dmat3 rec2020ToRec709(vec3(1.6605, -0.1246, -0.0182), vec3(-0.5876, 1.1329, -0.1006),
                              vec3(-0.0728, -0.0083, 1.1187));
  const dmat3 outsetInv(vec3(0.899796955911611, 0.11142098895748, 0.11142098895748),
                        vec3(0.0871996192028351, 0.875575586156966, 0.0871996192028349),
                        vec3(0.013003424885555, 0.0130034248855548, 0.801379391839686));
  // tonemapAgx on a value whose log encoding is interior reproduces the pipeline with these inverses.
  auto agxWith = [&](vec3 c) {
    const dmat3 inset(vec3(0.856627153315983, 0.137318972929847, 0.11189821299995),
                      vec3(0.0951212405381588, 0.761241990602591, 0.0767994186031903),
                      vec3(0.0482516061458583, 0.101439036467562, 0.811302368396859));
    vec3 v = inset * max(glm::inverse(rec2020ToRec709) * c, vec3(0.0));
    v = clamp((log2(max(v, vec3(1e-10))) + 12.47393) / (4.026069 + 12.47393), 0.0, 1.0);
    v = glm::inverse(outsetInv) * vec3(agxContrast(v.x), agxContrast(v.y), agxContrast(v.z));
    return clamp(rec2020ToRec709 * pow(max(v, vec3(0.0)), vec3(2.2)), 0.0, 1.0);
  };
  for (const vec3& c : {vec3(0.18), vec3(2.0, 0.8, 0.2), vec3(0.01, 0.5, 3.0)})
    EXPECT_NEAR(glm::length(tonemap(c, DE_TONEMAP_AGX) - agxWith(c)), 0.0, 1e-12);
  // Monotone in grey and bounded.
  double last = -1.0;
  for (double x = 1e-4; x < 1e4; x *= 1.1) {
    const double y = tonemap(vec3(x), DE_TONEMAP_AGX).y;
    EXPECT_GE(y, last);
    EXPECT_LE(y, 1.0);
    last = y;
  }
}

// Every curve: finite, in [0, 1], for negative, huge and non-finite-free inputs; names round-trip.
TEST(Shading, EveryToneCurveStaysInRange) {
  for (uint op = 0; op < DE_TONEMAP_COUNT; ++op) {
    for (double x : {-5.0, 0.0, 1e-30, 0.5, 1.0, 1e3, 1e30}) {
      const vec3 y = tonemap(vec3(x, 0.5 * x, 2.0 * x), op);
      for (int k = 0; k < 3; ++k) {
        EXPECT_TRUE(std::isfinite(y[k])) << tonemapName(op) << " " << x;
        EXPECT_GE(y[k], 0.0) << tonemapName(op) << " " << x;
        EXPECT_LE(y[k], 1.0) << tonemapName(op) << " " << x;
      }
    }
    EXPECT_EQ(tonemapFromName(tonemapName(op)), std::optional<uint32_t>(op));
  }
}

// ---- normal maps, texture transforms, the tint ----------------------------------------------------------

// The texel of a tangent-space normal m (unit): (m + 1) / 2.
vec3 texelOf(vec3 m) { return (m + 1.0) * 0.5; }

TEST(Shading, PerturbNormalMapsTheTangentFrame) {
  const vec3 n(0, 0, 1);
  const vec4 t(1, 0, 0, 1), tMirrored(1, 0, 0, -1);
  // The flat texel (0.5, 0.5, 1) is n itself; +x of the map is the tangent; +y the bitangent w cross(n, t).
  EXPECT_LT(length(perturbNormal(n, t, vec3(0.5, 0.5, 1.0), 1.0) - n), 1e-15);
  EXPECT_LT(length(perturbNormal(n, t, texelOf(normalize(vec3(1, 0, 1))), 1.0) - normalize(vec3(1, 0, 1))), 1e-15);
  EXPECT_LT(length(perturbNormal(n, t, texelOf(normalize(vec3(0, 1, 1))), 1.0) - normalize(vec3(0, 1, 1))), 1e-15);
  EXPECT_LT(length(perturbNormal(n, tMirrored, texelOf(normalize(vec3(0, 1, 1))), 1.0) - normalize(vec3(0, -1, 1))),
            1e-15);
  // scale multiplies x and y; 0 gives n, a negative scale mirrors the bumps.
  const vec3 m = texelOf(normalize(vec3(0.3, -0.2, 1)));
  const vec3 mx = 2.0 * m - 1.0;
  EXPECT_LT(length(perturbNormal(n, t, m, 2.0) - normalize(vec3(2 * mx.x, 2 * mx.y, mx.z))), 1e-15);
  EXPECT_LT(length(perturbNormal(n, t, m, 0.0) - n), 1e-15);
  EXPECT_LT(length(perturbNormal(n, t, m, -1.0) - normalize(vec3(-mx.x, -mx.y, mx.z))), 1e-15);
  // A tangent off the plane of n is made perpendicular first (Gram-Schmidt), and its length does not matter.
  EXPECT_LT(
      length(perturbNormal(n, vec4(3, 0, 2, 1), texelOf(normalize(vec3(1, 0, 1))), 1.0) - normalize(vec3(1, 0, 1))),
      1e-15);
  // Any frame: the result is unit and n-ward for an upward map (z > 0).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const vec3 nn = normalize(vec3(u(rng), u(rng), u(rng)));
    const vec3 tt = vec3(u(rng), u(rng), u(rng));
    const vec3 texel = vec3(0.5 * u(rng) + 0.5, 0.5 * u(rng) + 0.5, 0.25 * u(rng) + 0.75);
    const vec3 p = perturbNormal(nn, vec4(tt, u(rng)), texel, 1.0);
    EXPECT_NEAR(length(p), 1.0, 1e-12);
    EXPECT_GT(dot(p, nn), 0.0);
  }
}

// Degenerate tangent frames and maps give n itself, never a NaN: a tangent along n (or within 1e-3 rad of
// it), zero or NaN; a filtered map shorter than 1e-3 (texels averaging to 0.5) or NaN; a NaN scale.
TEST(Shading, PerturbNormalFallsBackToTheNormal) {
  const vec3 n = normalize(vec3(1, 2, 3));
  const vec3 tilted = texelOf(normalize(vec3(1, 1, 1)));
  const double nan = std::nan("");
  const vec4 ts[] = {vec4(n, 1.0),     vec4(-n, -1.0),     vec4(n + 5e-4 * normalize(cross(n, vec3(1, 0, 0))), 1.0),
                     vec4(0, 0, 0, 1), vec4(nan, 0, 0, 1), vec4(0, nan, 1, 1)};
  for (const vec4& t : ts) EXPECT_EQ(perturbNormal(n, t, tilted, 1.0), n);
  // Just above the threshold the frame is used.
  const vec4 near(n + 2e-3 * normalize(cross(n, vec3(1, 0, 0))), 1.0);
  EXPECT_NE(perturbNormal(n, near, tilted, 1.0), n);
  const vec4 t(normalize(cross(n, vec3(0, 0, 1))), 1.0);
  for (const vec3& texel : {vec3(0.5, 0.5, 0.5), vec3(0.5 + 4e-4, 0.5, 0.5), vec3(nan, 0.5, 1.0), vec3(0.5, 0.5, nan)})
    EXPECT_EQ(perturbNormal(n, t, texel, 1.0), n);
  EXPECT_EQ(perturbNormal(n, t, tilted, nan), n);
  EXPECT_NE(perturbNormal(n, t, vec3(0.5 + 1e-3, 0.5, 0.5), 1.0), n);  // |m| = 2e-3: a direction
}

TEST(Shading, TransformUvAndTint) {
  // KHR_texture_transform's rows: offset (0.25, -0.5), rotation 0.5, scale (2, 3).
  const double c = std::cos(0.5), s = std::sin(0.5);
  const vec4 r0(2 * c, 3 * s, 0.25, 0), r1(-2 * s, 3 * c, -0.5, 0);
  const vec2 uv(0.3, 0.7);
  const vec2 out = transformUv(r0, r1, uv);
  EXPECT_NEAR(out.x, 2 * c * 0.3 + 3 * s * 0.7 + 0.25, 1e-15);
  EXPECT_NEAR(out.y, -2 * s * 0.3 + 3 * c * 0.7 - 0.5, 1e-15);
  EXPECT_EQ(transformUv(vec4(1, 0, 0, 0), vec4(0, 1, 0, 0), uv), uv);
  EXPECT_EQ(tintReflection(vec3(2, 3, 4), vec4(0.5, 1, 0.25, 0.1), vec4(1, 0.5, 2, 0)), vec3(1, 1.5, 2));
}

}  // namespace
}  // namespace diffenv::shading

namespace diffenv::shading {
namespace {

// --view: each debug view's display value, and the linear value it writes, which the display of debug views
// (displayForView: no exposure, the clamp curve, sRGB) turns back into exactly that display value.
TEST(Shading, DebugViewsShowTheirValuesThroughTheirDisplay) {
  const DisplaySettings d = displayForView(DisplaySettings{3.0f, DE_TONEMAP_AGX}, DE_VIEW_NORMAL);
  EXPECT_EQ(d.exposureEv, 0.0f);
  EXPECT_EQ(d.tonemap, DE_TONEMAP_CLAMP);
  EXPECT_EQ(displayForView(DisplaySettings{3.0f, DE_TONEMAP_AGX}, DE_VIEW_SHADED).tonemap, DE_TONEMAP_AGX);
  const vec3 n = normalize(vec3(0.3, -0.8, 0.5));
  const vec2 uv(1.25, -0.375);
  for (uint view = DE_VIEW_ROUGHNESS; view < DE_VIEW_COUNT; ++view)
    for (double t : {0.0, 0.1, 0.25, 0.5, 0.9, 1.0}) {
      const vec3 shown = displayColor(debugViewColor(view, t, n, uv), 1.0, DE_TONEMAP_CLAMP);
      const vec3 want = debugViewDisplay(view, t, n, uv);
      EXPECT_NEAR(glm::length(shown - want), 0.0, 1e-12) << view << " " << t;
    }
  EXPECT_EQ(debugViewDisplay(DE_VIEW_ROUGHNESS, 0.3, n, uv), vec3(0.3));
  EXPECT_NEAR(glm::length(debugViewDisplay(DE_VIEW_NORMAL, 0.3, n, uv) - (0.5 * n + 0.5)), 0.0, 1e-15);
  EXPECT_NEAR(glm::length(debugViewDisplay(DE_VIEW_UV, 0.3, n, uv) - vec3(0.25, 0.625, 0.0)), 0.0, 1e-15);
  // The cone view: the half-angle over 0 .. 90 degrees through turbo (dark at 0, blue, green-yellow in the
  // middle, red, dark red at 90 degrees), so t = 0.5 (45 degrees) is turbo(0.5).
  EXPECT_EQ(debugViewDisplay(DE_VIEW_CONE, 0.5, n, uv), turboColor(0.5));
  const vec3 lo = turboColor(0.0), blue = turboColor(0.15), mid = turboColor(0.5), hi = turboColor(1.0);
  EXPECT_LT(lo.x + lo.y + lo.z, 0.5);
  EXPECT_GT(blue.z, 2.0 * blue.x);
  EXPECT_GT(mid.y, 0.8);
  EXPECT_GT(hi.x, 4.0 * hi.z);
  EXPECT_LT(hi.x + hi.y + hi.z, 1.0);
  for (double x = 0.0; x <= 1.0; x += 0.01) {
    const vec3 c = turboColor(x);
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(c[k] >= 0.0 && c[k] <= 1.0);
  }
}

// The blurred background is the estimator at the view ray as the axis: with t > 0 exactly what a surface whose
// cone axis is v would get (estimateAtAxis), after the environment rotation.
TEST(Shading, BackgroundIsTheKernelAboutTheViewRay) {
  const vec3 v = normalize(vec3(0.2, 0.4, -0.9));
  const vec2 rot(std::cos(0.7), std::sin(0.7));
  struct Env {
    static vec3 lookup(const void*, vec3 d, real) { return vec3(1.0 + d.x, 2.0 + d.y * d.y, 0.5 + 0.25 * d.z); }
  };
  LookupContext ctx;
  ctx.env = Env::lookup;
  ScopedLookup scope(ctx);
  for (uint method : {uint(DE_METHOD_PAPER), uint(DE_METHOD_STRATIFIED), uint(DE_METHOD_FILTERED)}) {
    const vec3 a = shadeBackground(v, 0.4, method, 17u, 3u, 32u, 0.0, 256.0, 128.0, rot);
    const vec3 b = estimateAtAxis(envFromWorld(v, rot), 0.4, method, 17u, 3u, 32u, 0.0, 256.0, 128.0);
    EXPECT_EQ(a, b) << method;
    // The cone about v: the mean over it of a linear function is that function at a point along v (the
    // kernel is symmetric about its axis), so x and z scale by the same factor.
    const vec3 vm = envFromWorld(v, rot);
    EXPECT_NEAR((a.x - 1.0) / vm.x, (a.z - 0.5) / (0.25 * vm.z), 0.2) << method;
    EXPECT_GT((a.x - 1.0) / vm.x, 0.5) << method;  // along +v, not -v
  }
}

}  // namespace
}  // namespace diffenv::shading
