// camera_test.cpp — a camera of the file as an orbit camera: the same view matrix for any yaw and pitch (the
// poles included), aimed at the scene's centre; roll and orthographic lenses are noted, not silently changed.
#include "renderer/core/camera.h"

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

namespace diffenv {
namespace {

// What a glTF node holding a camera would say for the view of `cam`.
SceneCamera sceneCameraOf(const OrbitCamera& cam) {
  const glm::dmat4 inv = glm::inverse(glm::dmat4(cameraMatrices(cam, 64, 48).view));
  SceneCamera c;
  c.eye = glm::dvec3(inv[3]);
  c.forward = glm::normalize(-glm::dvec3(inv[2]));
  c.up = glm::normalize(glm::dvec3(inv[1]));
  c.yfovDeg = cam.fovYDeg;
  return c;
}

void expectSameView(const OrbitCamera& a, const OrbitCamera& b) {
  const CameraMatrices ma = cameraMatrices(a, 64, 48), mb = cameraMatrices(b, 64, 48);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(ma.view[i][j], mb.view[i][j], 1e-4) << i << "," << j;
  EXPECT_NEAR(glm::length(ma.eye - mb.eye), 0.0, 1e-4);
  EXPECT_NEAR(a.fovYDeg, b.fovYDeg, 1e-9);
}

TEST(Camera, ASceneCameraIsTheOrbitCameraOfTheSameView) {
  Scene scene = makeSphereScene(16, 8);
  for (double yaw : {-170.0, -30.0, 0.0, 45.0, 120.0})
    for (double pitch : {-90.0, -60.0, 0.0, 15.0, 89.0, 90.0}) {
      OrbitCamera cam = defaultCamera(scene);
      cam.yawDeg = yaw, cam.pitchDeg = pitch, cam.distance = 3.5, cam.fovYDeg = 30.0;
      std::string note = "unset";
      const OrbitCamera back = orbitFromSceneCamera(sceneCameraOf(cam), scene, &note);
      SCOPED_TRACE(testing::Message() << "yaw " << yaw << " pitch " << pitch);
      EXPECT_EQ(note, "");
      // (sceneCameraOf reads cameraMatrices' float view matrix: agreement to float precision)
      EXPECT_NEAR(back.pitchDeg, pitch, 1e-4);
      EXPECT_NEAR(back.distance, 3.5, 1e-6);
      EXPECT_NEAR(glm::length(back.target - cam.target), 0.0, 1e-6);
      expectSameView(cam, back);
    }
}

TEST(Camera, OffCentreRollAndOrthographicCameras) {
  Scene scene = makeSphereScene(16, 8);
  SceneCamera c;
  c.eye = {3.0, 0.0, 5.0};  // looking down -Z, past the centre: aimed at the nearest point of its ray
  c.yfovDeg = 50.0;
  std::string note;
  OrbitCamera o = orbitFromSceneCamera(c, scene, &note);
  EXPECT_EQ(note, "");
  EXPECT_NEAR(o.yawDeg, 0.0, 1e-9);
  EXPECT_NEAR(o.target.x, 3.0, 1e-9);
  EXPECT_NEAR(o.target.z, 0.0, 1e-9);
  EXPECT_NEAR(o.distance * o.radius, 5.0, 1e-9);
  c.eye = {0.0, 0.0, -5.0};  // the centre behind it: a radius ahead
  o = orbitFromSceneCamera(c, scene, &note);
  EXPECT_NEAR(o.distance, 1.0, 1e-9);
  c.eye = {0.0, 0.0, 5.0};
  c.up = glm::normalize(glm::dvec3(1.0, 1.0, 0.0));  // rolled 45 degrees
  o = orbitFromSceneCamera(c, scene, &note);
  EXPECT_NE(note.find("roll of 45.0 deg"), std::string::npos) << note;
  c.up = {0.0, 1.0, 0.0};
  c.orthographic = true;
  c.ymag = 5.0 * std::tan(glm::radians(20.0));  // the height a 40 degree lens sees 5 units ahead
  o = orbitFromSceneCamera(c, scene, &note);
  EXPECT_NE(note.find("orthographic"), std::string::npos);
  EXPECT_NEAR(o.fovYDeg, 40.0, 1e-9);
}

}  // namespace
}  // namespace diffenv
