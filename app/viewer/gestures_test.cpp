// gestures_test.cpp — orbit/pan/zoom: no flip at the poles, the model follows the cursor; Shift-drag turns the environment.
#include "app/viewer/gestures.h"

#include <cmath>

#include <gtest/gtest.h>

#include "renderer/core/settings.h"
#include "renderer/core/shading.h"

namespace diffenv {
namespace {

OrbitCamera unitCamera() {
  OrbitCamera c;
  c.yawDeg = 0.0;
  c.pitchDeg = 0.0;
  c.distance = 3.0;
  c.radius = 1.0;
  return c;
}

TEST(ViewerCamera, OrbitClampsPitchAndNeverFlipsUp) {
  OrbitCamera c = unitCamera();
  for (int i = 0; i < 100; ++i) orbit(c, 0.0, 50.0);  // far past the pole
  EXPECT_DOUBLE_EQ(c.pitchDeg, 90.0);
  CameraMatrices m = cameraMatrices(c, 640, 480);
  // At the pole the camera is above the target, and its up vector is still the view's -Z (no roll flip).
  EXPECT_GT(m.eye.y, 2.9f);
  glm::vec3 up(m.view[0][1], m.view[1][1], m.view[2][1]);
  EXPECT_LT(up.z, -0.99f);
  for (int i = 0; i < 100; ++i) orbit(c, 0.0, -50.0);
  EXPECT_DOUBLE_EQ(c.pitchDeg, -90.0);
  EXPECT_LT(cameraMatrices(c, 640, 480).eye.y, -2.9f);
}

TEST(ViewerCamera, DraggingRightTurnsTheFrontRight) {
  OrbitCamera c = unitCamera();
  orbit(c, 100.0, 0.0);
  CameraMatrices m = cameraMatrices(c, 640, 480);
  // The point of the model that faced the camera (+Z) moves to the right of the screen.
  glm::vec4 p = m.viewProj * glm::vec4(0.0f, 0.0f, 1.0f, 1.0f);
  EXPECT_GT(p.x / p.w, 0.1f);
  // Dragging down tips the top toward the viewer: the camera rises.
  orbit(c, 0.0, 100.0);
  EXPECT_GT(cameraMatrices(c, 640, 480).eye.y, 0.5f);
}

TEST(ViewerCamera, YawStaysBounded) {
  OrbitCamera c = unitCamera();
  for (int i = 0; i < 1000; ++i) orbit(c, 97.0, 0.0);
  EXPECT_LE(std::abs(c.yawDeg), 180.0);
}

TEST(ViewerCamera, PanMovesTheTargetWithTheCursor) {
  OrbitCamera c = unitCamera();
  CameraMatrices before = cameraMatrices(c, 640, 480);
  glm::vec4 origin = before.viewProj * glm::vec4(0, 0, 0, 1);
  pan(c, 64.0, 0.0, 640, 480);
  CameraMatrices after = cameraMatrices(c, 640, 480);
  glm::vec4 moved = after.viewProj * glm::vec4(0, 0, 0, 1);
  // The world origin moved right on screen by about 64 pixels (NDC 2/640 per pixel).
  EXPECT_NEAR((moved.x / moved.w - origin.x / origin.w) * 320.0, 64.0, 1.0);
  pan(c, 0.0, 48.0, 640, 480);
  glm::vec4 down = cameraMatrices(c, 640, 480).viewProj * glm::vec4(0, 0, 0, 1);
  EXPECT_NEAR((down.y / down.w - moved.y / moved.w) * 240.0, 48.0, 1.0);  // Vulkan NDC y points down
}

TEST(ViewerCamera, ZoomResolvesFramingAndStaysFinite) {
  OrbitCamera c = unitCamera();
  c.distance = 0.0;
  double framed = effectiveDistance(c, 800, 600);
  zoom(c, 1.0, 800, 600);
  EXPECT_LT(c.distance, framed);
  for (int i = 0; i < 1000; ++i) zoom(c, 10.0, 800, 600);
  EXPECT_GE(c.distance, 1e-3);
  for (int i = 0; i < 1000; ++i) zoom(c, -10.0, 800, 600);
  EXPECT_LE(c.distance, 1e6);
}

TEST(ViewerCamera, FrameModelRestoresTargetKeepsDirection) {
  OrbitCamera home = unitCamera();
  home.target = glm::dvec3(1, 2, 3);
  OrbitCamera c = home;
  orbit(c, 30, 40);
  pan(c, 100, 100, 640, 480);
  zoom(c, 3, 640, 480);
  double yaw = c.yawDeg, pitch = c.pitchDeg;
  frameModel(c, home);
  EXPECT_EQ(c.target, home.target);
  EXPECT_EQ(c.distance, 0.0);
  EXPECT_EQ(c.yawDeg, yaw);
  EXPECT_EQ(c.pitchDeg, pitch);
}

// Shift + left drag: right moves the map's features right from the default camera (its u grows to the
// right, and +rho moves features to lower u), at the orbit's rate, wrapped into (-180, 180].
TEST(ViewerCamera, ShiftDragTurnsTheEnvironment) {
  EXPECT_DOUBLE_EQ(rotateEnvironment(0.0, 100.0), -100.0 * kOrbitDegPerPixel);
  EXPECT_DOUBLE_EQ(rotateEnvironment(170.0, -100.0), 170.0 + 30.0 - 360.0);
  EXPECT_DOUBLE_EQ(rotateEnvironment(10.0, std::nan("")), 10.0);
  // The direction: a feature at the map's u = 0.5 + delta (right of centre seen down -Z) after a drag to
  // the right is read further right still, i.e. the lookup of a direction right of it reads the feature.
  const double rho = rotateEnvironment(0.0, 100.0);
  const glm::dvec2 rot = envRotationCosSin(rho);
  const glm::dvec3 world(std::sin(glm::radians(30.0)), 0.0, -std::cos(glm::radians(30.0)));  // 30 deg right of -Z
  const double u = shading::dirToLatLong(shading::envFromWorld(world, rot)).x;
  EXPECT_NEAR(u, 0.5 + (30.0 + rho) / 360.0, 1e-12);
  EXPECT_LT(u, shading::dirToLatLong(world).x);  // what is seen at 30 deg right was left of it before
}

}  // namespace
}  // namespace diffenv
