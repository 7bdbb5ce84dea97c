// pick_test.cpp — shadePixel: the shading point under a pixel is the one the reference integrates.
#include "renderer/cpu/pick.h"

#include <cmath>

#include <gtest/gtest.h>

#include "renderer/core/shading.h"
#include "renderer/cpu/reference.h"

namespace diffenv {
namespace {

namespace sh = shading;

TEST(ShadePixel, CentreOfTheSphereLooksBackAtTheEye) {
  const Scene scene = makeSphereScene(32, 16);
  const Bvh bvh(scene);
  OrbitCamera oc = defaultCamera(scene);
  const CameraMatrices cam = cameraMatrices(oc, 64, 48);
  ShadingSettings s;
  s.roughnessMode = RoughnessMode::Uniform;
  s.uniformRoughness = 0.4f;
  const PixelShading p = shadePixel(scene, bvh, cam, 64, 48, 32, 24, s);
  ASSERT_TRUE(p.hit);
  EXPECT_NEAR(p.roughness, 0.4, 1e-6);
  // Near the centre of a sphere seen head on, n ~ -v and r ~ -v; b lies between n and r.
  EXPECT_GT(glm::dot(p.normal, -p.view), 0.99);
  EXPECT_GT(glm::dot(p.reflection, -p.view), 0.97);
  EXPECT_NEAR(glm::length(p.axis), 1.0, 1e-12);
  EXPECT_NEAR(p.halfAngle, 0.4 * DE_PI / 2.0, 1e-6);
  const glm::dvec3 b = sh::coneAxis(p.normal, p.reflection, p.roughness);
  EXPECT_LT(glm::length(b - p.axis), 1e-12);
  // A corner pixel misses the sphere.
  EXPECT_FALSE(shadePixel(scene, bvh, cam, 64, 48, 0, 0, s).hit);
}

// The point, t and b of shadePixel give the reference's value at that pixel: the cone view shows the
// shading point that the ground truth (and the shader) use.
TEST(ShadePixel, AgreesWithTheReference) {
  const Scene scene = makeSphereScene(24, 12);
  const Bvh bvh(scene);
  const Environment env = makeBuiltinEnvironment(64);
  const int w = 12, h = 9;
  const CameraMatrices cam = cameraMatrices(defaultCamera(scene), w, h);
  ShadingSettings s;
  s.roughnessMode = RoughnessMode::Checker;
  s.checkerA = 0.15f;
  s.checkerB = 0.6f;
  s.background = false;  // misses: alpha 0
  ReferenceOptions o;
  o.width = w;
  o.height = h;
  o.threads = 1;
  const ImageRGBA ref = renderReference(scene, env, cam, s, o);
  int hits = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const PixelShading p = shadePixel(scene, bvh, cam, w, h, x, y, s);
      const float* px = &ref.rgba[(size_t(y) * w + x) * 4];
      ASSERT_EQ(p.hit, px[3] == 1.0f) << x << "," << y;
      if (!p.hit) continue;
      ++hits;
      const glm::dvec3 c = kernelExpectation(env, p.axis, p.roughness, o.samplesPerTexel);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], px[k], 1e-5 * (1.0 + std::abs(c[k]))) << x << "," << y;
    }
  EXPECT_GT(hits, 20);
}

// With --env-rotation the directions are in the map's frame: r and b turn by -rho about +Y, t does not.
TEST(ShadePixel, DirectionsInTheMapsFrame) {
  const Scene scene = makeSphereScene(24, 12);
  const Bvh bvh(scene);
  const CameraMatrices cam = cameraMatrices(defaultCamera(scene), 40, 30);
  ShadingSettings s;
  s.roughnessMode = RoughnessMode::Uniform;
  s.uniformRoughness = 0.3f;
  const PixelShading a = shadePixel(scene, bvh, cam, 40, 30, 23, 11, s);
  s.envRotationDeg = 90.0f;
  const PixelShading b = shadePixel(scene, bvh, cam, 40, 30, 23, 11, s);
  ASSERT_TRUE(a.hit && b.hit);
  const glm::dvec2 rot = envRotationCosSin(90.0);
  EXPECT_LT(glm::length(sh::envFromWorld(a.reflection, rot) - b.reflection), 1e-12);
  EXPECT_LT(glm::length(sh::envFromWorld(a.axis, rot) - b.axis), 1e-12);
  EXPECT_EQ(a.roughness, b.roughness);
  EXPECT_LT(glm::length(a.position - b.position), 1e-15);
}

}  // namespace
}  // namespace diffenv
