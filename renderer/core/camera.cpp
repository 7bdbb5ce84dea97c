// camera.cpp — orbit camera matrices without singularities at the poles or at zero size.
#include "renderer/core/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

OrbitCamera orbitFromSceneCamera(const SceneCamera& c, const Scene& scene, std::string* note) {
  OrbitCamera cam = defaultCamera(scene);
  std::string notes;
  const glm::dvec3 f = glm::normalize(c.forward);
  double ahead = glm::dot(cam.target - c.eye, f);
  if (!(ahead > 1e-3 * cam.radius)) ahead = cam.radius;
  cam.target = c.eye + f * ahead;
  cam.distance = std::clamp(ahead / cam.radius, 1e-3, 1e6);
  // forward = Ry(yaw) Rx(-pitch) (0, 0, -1) = (-cos p sin y, -sin p, -cos p cos y) (cameraMatrices' view, inverted).
  const double pitch = std::asin(std::clamp(-f.y, -1.0, 1.0));
  double yaw = 0.0;
  if (std::hypot(f.x, f.z) > 1e-9) yaw = std::atan2(-f.x, -f.z);
  else if (pitch > 0.0) yaw = std::atan2(-c.up.x, -c.up.z);  // straight down: the up vector says the yaw
  else yaw = std::atan2(c.up.x, c.up.z);
  cam.yawDeg = glm::degrees(yaw);
  cam.pitchDeg = glm::degrees(pitch);
  if (c.orthographic) {
    cam.fovYDeg = glm::degrees(2.0 * std::atan(std::abs(c.ymag) / ahead));
    notes = "orthographic: drawn as a perspective camera of the same height at the target";
  } else {
    cam.fovYDeg = c.yfovDeg;
  }
  cam.fovYDeg = std::clamp(cam.fovYDeg, 1.0, 170.0);
  // The orbit's up vector, Ry(yaw) Rx(-pitch) (0, 1, 0), against the camera's: the roll it cannot hold.
  const glm::dvec3 up0(-std::sin(pitch) * std::sin(yaw), std::cos(pitch), -std::sin(pitch) * std::cos(yaw));
  const double roll = glm::degrees(std::atan2(glm::dot(glm::cross(up0, c.up), f), glm::dot(up0, c.up)));
  if (std::abs(roll) > 0.01) {
    char text[96];
    std::snprintf(text, sizeof text, "a roll of %.1f deg is not kept (the orbit camera keeps +Y up)", roll);
    notes += (notes.empty() ? "" : "; ") + std::string(text);
  }
  if (note) *note = notes;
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
