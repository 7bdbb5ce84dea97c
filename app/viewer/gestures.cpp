// gestures.cpp — orbit, pan and zoom on OrbitCamera's yaw/pitch/distance/target.
#include "app/viewer/gestures.h"

#include <algorithm>
#include <cmath>

#include "renderer/core/settings.h"

namespace diffenv {

void orbit(OrbitCamera& cam, double dx, double dy) {
  if (!std::isfinite(dx) || !std::isfinite(dy)) return;
  double yaw = std::fmod(cam.yawDeg - dx * kOrbitDegPerPixel, 360.0);
  cam.yawDeg = yaw < -180.0 ? yaw + 360.0 : yaw > 180.0 ? yaw - 360.0 : yaw;
  cam.pitchDeg = std::clamp(cam.pitchDeg + dy * kOrbitDegPerPixel, -90.0, 90.0);
}

double rotateEnvironment(double degrees, double dx) {
  if (!std::isfinite(dx) || !std::isfinite(degrees)) return wrapDegrees(degrees);
  return wrapDegrees(degrees - dx * kOrbitDegPerPixel);  // +rho moves the map's features to lower u
}

void rotateEnvironment(ShadingSettings& s, double dx) {
  s.envRotationDeg = float(rotateEnvironment(s.envRotationDeg, dx));
}

double effectiveDistance(const OrbitCamera& cam, int fbWidth, int fbHeight) {
  if (cam.distance > 0.0 && std::isfinite(cam.distance)) return cam.distance;
  double aspect = (fbWidth > 0 && fbHeight > 0) ? double(fbWidth) / double(fbHeight) : 1.0;
  return framingDistance(cam.fovYDeg, aspect);
}

void pan(OrbitCamera& cam, double dx, double dy, int fbWidth, int fbHeight) {
  if (!std::isfinite(dx) || !std::isfinite(dy) || fbHeight <= 0) return;
  CameraMatrices m = cameraMatrices(cam, fbWidth, fbHeight);
  glm::dvec3 right(m.view[0][0], m.view[1][0], m.view[2][0]);
  glm::dvec3 up(m.view[0][1], m.view[1][1], m.view[2][1]);
  double dist = effectiveDistance(cam, fbWidth, fbHeight) * cam.radius;
  double worldPerPixel = 2.0 * dist * std::tan(glm::radians(cam.fovYDeg) * 0.5) / double(fbHeight);
  cam.target += (-dx * right + dy * up) * worldPerPixel;
}

void zoom(OrbitCamera& cam, double steps, int fbWidth, int fbHeight) {
  if (!std::isfinite(steps)) return;
  double d = effectiveDistance(cam, fbWidth, fbHeight) * std::pow(0.88, steps);
  cam.distance = std::clamp(d, 1e-3, 1e6);
}

void frameModel(OrbitCamera& cam, const OrbitCamera& home) {
  cam.target = home.target;
  cam.radius = home.radius;
  cam.distance = 0.0;
}

}  // namespace diffenv
