// camera.cpp — orbit camera matrices without singularities at the poles or at zero size.
#include "renderer/core/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace diffenv {

double framingDistance(double fovYDeg, double aspect) {
  double halfY = glm::radians(std::clamp(fovYDeg, 1.0, 170.0)) * 0.5;
  double halfX = std::atan(std::tan(halfY) * std::max(aspect, 1e-3));
  double half = std::min(halfX, halfY);
  return 1.35 / std::sin(half);  // the bounding sphere fills ~3/4 of the shorter side
}

OrbitCamera defaultCamera(const Scene& scene) {
  OrbitCamera cam;
  cam.target = glm::dvec3(scene.bounds.center());
  double r = scene.radius > 0.0f ? scene.radius : scene.bounds.radius();
  cam.radius = (std::isfinite(r) && r > 1e-12) ? r : 1.0;
  return cam;
}

CameraMatrices cameraMatrices(const OrbitCamera& cam, int width, int height) {
  double aspect = (width > 0 && height > 0) ? double(width) / double(height) : 1.0;
  double radius = (std::isfinite(cam.radius) && cam.radius > 0.0) ? cam.radius : 1.0;
  double dist = cam.distance > 0.0 && std::isfinite(cam.distance) ? cam.distance : framingDistance(cam.fovYDeg, aspect);
  dist = std::clamp(dist, 1e-3, 1e6) * radius;
  double yaw = glm::radians(std::isfinite(cam.yawDeg) ? cam.yawDeg : 0.0);
  double pitch = glm::radians(std::clamp(std::isfinite(cam.pitchDeg) ? cam.pitchDeg : 0.0, -90.0, 90.0));
  glm::dvec3 target = (std::isfinite(cam.target.x) && std::isfinite(cam.target.y) && std::isfinite(cam.target.z))
                          ? cam.target
                          : glm::dvec3(0.0);

  // view = T(0,0,-dist) * Rx(pitch) * Ry(-yaw) * T(-target): no look-at, so no flip at pitch +-90.
  glm::dmat4 view(1.0);
  view = glm::translate(view, glm::dvec3(0.0, 0.0, -dist));
  view = glm::rotate(view, pitch, glm::dvec3(1.0, 0.0, 0.0));
  view = glm::rotate(view, -yaw, glm::dvec3(0.0, 1.0, 0.0));
  view = glm::translate(view, -target);

  // Near and far planes bracket the bounding sphere, and never collapse.
  double nearPlane = std::max(dist - 1.5 * radius, dist * 1e-3);
  double farPlane = std::max(dist + 1.5 * radius, nearPlane * 2.0);
  glm::dmat4 proj =
      glm::perspectiveRH_ZO(glm::radians(std::clamp(cam.fovYDeg, 1.0, 170.0)), aspect, nearPlane, farPlane);
  proj[1][1] *= -1.0;  // Vulkan: y points down in clip space

  CameraMatrices m;
  m.view = glm::mat4(view);
  m.proj = glm::mat4(proj);
  glm::dmat4 vp = proj * view;
  m.viewProj = glm::mat4(vp);
  m.invViewProj = glm::mat4(glm::inverse(vp));
  m.eye = glm::vec3(glm::dvec3(glm::inverse(view)[3]));
  return m;
}

}  // namespace diffenv
