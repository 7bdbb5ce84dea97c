// cone_view_test.cpp — the cone view draws the estimator's own samples, inside the kernel's cone.
#include "app/viewer/cone_view.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "renderer/core/shading.h"

namespace diffenv {
namespace {

namespace sh = shading;
using glm::dvec3;

PixelShading pointWith(dvec3 n, dvec3 v, double t) {
  PixelShading p;
  p.hit = true;
  p.view = glm::normalize(v);
  p.normal = sh::faceViewer(glm::normalize(n), p.view);
  p.reflection = sh::reflectRay(p.view, p.normal);
  p.roughness = t;
  p.axis = sh::coneAxis(p.normal, p.reflection, t);
  p.halfAngle = sh::coneHalfAngle(t);
  return p;
}

// Records every direction the estimator looks up.
std::vector<dvec3>* gRecorded = nullptr;
dvec3 recordEnv(const void*, dvec3 d, double) {
  gRecorded->push_back(d);
  return dvec3(0.0);
}

TEST(ConeView, SamplesAreTheEstimatorsLookups) {
  const PixelShading p = pointWith(dvec3(0.2, 1.0, 0.1), dvec3(0.3, -0.5, -1.0), 0.35);
  const double envH = 512.0;
  for (uint32_t method : {DE_METHOD_PAPER, DE_METHOD_STRATIFIED, DE_METHOD_FILTERED}) {
    ShadingSettings s;
    s.method = method;
    s.samples = 8;
    s.seed = 7;
    const uint32_t px = 31, py = 17, frames = 3;
    const ConeSamples c = coneSampleDirections(p, s, px, py, frames, envH, 4096);
    ASSERT_EQ(c.perFrame, sh::samplesForRoughness(p.roughness, s.samples, envH));
    ASSERT_EQ(c.frames, frames);
    ASSERT_EQ(c.dirs.size(), size_t(c.perFrame) * frames);
    std::vector<dvec3> seen;
    gRecorded = &seen;
    sh::LookupContext ctx;
    ctx.env = recordEnv;
    sh::ScopedLookup scope(ctx);
    const uint32_t pixel = sh::pixelSeed(px, py, s.seed);
    for (uint32_t k = 0; k < frames; ++k)
      sh::shadeDiffused(p.normal, p.view, p.roughness, method, pixel, k, s.samples, 0.0, 2.0 * envH, envH,
                        glm::dvec2(1.0, 0.0));
    gRecorded = nullptr;
    ASSERT_EQ(seen.size(), c.dirs.size()) << methodName(method);
    for (size_t i = 0; i < seen.size(); ++i) EXPECT_LT(glm::length(seen[i] - c.dirs[i]), 1e-12) << methodName(method);
  }
}

TEST(ConeView, SamplesFillTheConeWithTheKernelsMean) {
  const PixelShading p = pointWith(dvec3(0.0, 1.0, 0.0), dvec3(0.6, -0.4, 0.2), 0.5);
  ShadingSettings s;
  s.method = DE_METHOD_STRATIFIED;
  s.samples = 16;
  const ConeSamples c = coneSampleDirections(p, s, 3, 4, 512, 1024.0, 4096);
  EXPECT_EQ(c.frames, 4096u / c.perFrame);  // capped by maxDirs
  dvec3 mean(0.0);
  for (const dvec3& d : c.dirs) {
    EXPECT_LE(std::acos(std::clamp(glm::dot(d, p.axis), -1.0, 1.0)), p.halfAngle + 1e-9);
    mean += d;
  }
  mean /= double(c.dirs.size());
  // E[d] = (sin a / a) b for the paper's kernel (angle from b uniform in [0, a]).
  const dvec3 expected = (std::sin(p.halfAngle) / p.halfAngle) * p.axis;
  EXPECT_LT(glm::length(mean - expected), 0.01);
}

TEST(ConeView, MirrorAndPrefiltered) {
  const PixelShading mirror = pointWith(dvec3(0, 0, 1), dvec3(0.1, 0.0, -1.0), 0.0);
  ShadingSettings s;
  const ConeSamples m = coneSampleDirections(mirror, s, 0, 0, 10, 256.0, 1024);
  ASSERT_EQ(m.dirs.size(), 1u);
  EXPECT_LT(glm::length(m.dirs[0] - mirror.reflection), 1e-15);
  s.method = DE_METHOD_PREFILTERED;
  const ConeSamples pf =
      coneSampleDirections(pointWith(dvec3(0, 0, 1), dvec3(0.1, 0.0, -1.0), 0.3), s, 0, 0, 10, 256.0, 1024);
  EXPECT_TRUE(pf.lookupOnly);
  EXPECT_TRUE(pf.dirs.empty());
  PixelShading miss;
  EXPECT_TRUE(coneSampleDirections(miss, ShadingSettings{}, 0, 0, 1, 256.0, 1024).dirs.empty());
}

TEST(ConeView, OutlineIsTheRimAndSplitsAtTheSeam) {
  const double a = 0.4;
  // b straight along +Z looks at u = 0 / 1: the rim crosses the seam.
  for (dvec3 b : {dvec3(0, 0, 1), dvec3(0, 0, -1), glm::normalize(dvec3(0.3, 0.9, -0.2)), dvec3(0, 1, 0)}) {
    const auto lines = coneOutline(b, a, 200);
    ASSERT_FALSE(lines.empty());
    size_t points = 0;
    for (const auto& line : lines)
      for (size_t i = 0; i < line.size(); ++i) {
        ++points;
        const dvec3 d = sh::latLongToDir(line[i]);
        EXPECT_NEAR(std::acos(std::clamp(glm::dot(d, b), -1.0, 1.0)), a, 1e-9);
        if (i > 0) { EXPECT_LT(std::abs(line[i].x - line[i - 1].x), 0.5); }
      }
    EXPECT_EQ(points, 201u);
  }
  EXPECT_GE(coneOutline(dvec3(0, 0, 1), a, 200).size(), 2u);
  EXPECT_EQ(coneOutline(dvec3(0, 0, -1), a, 200).size(), 1u);
  EXPECT_TRUE(coneOutline(dvec3(0, 0, 1), 0.0, 200).empty());
}

TEST(ConeView, ThumbnailUsesTheDisplayCurve) {
  Environment env = makeBuiltinEnvironment(64);
  for (EnvLevel& l : env.levels)
    for (size_t i = 0; i < l.rgba.size(); i += 4) l.rgba[i] = 0.18f, l.rgba[i + 1] = 0.5f, l.rgba[i + 2] = 2.0f;
  DisplaySettings d;
  d.exposureEv = 1.0f;
  const std::vector<uint32_t> t = environmentThumbnail(env, 16, 8, d);
  ASSERT_EQ(t.size(), 128u);
  const dvec3 c = sh::displayColor(dvec3(0.18, 0.5, 2.0), 2.0, d.tonemap);
  for (uint32_t v : t)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(int((v >> (8 * k)) & 255u), int(std::lround(c[k] * 255.0)));
}

}  // namespace
}  // namespace diffenv
