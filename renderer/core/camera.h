// camera.h — the orbit camera and the matrices the GPU and the CPU reference both use.
#pragma once
#include <string>

#include <glm/glm.hpp>

#include "renderer/core/scene.h"

namespace diffenv {

struct OrbitCamera {
  double yawDeg = 30.0;    // about +Y, 0 looks down -Z
  double pitchDeg = 15.0;  // positive looks down on the model; clamped to [-90, 90]
  double distance = 0.0;   // in bounding radii; <= 0 means "frame the model"
  glm::dvec3 target{0.0};  // orbit centre (the model's bounds centre unless panned)
  double radius = 1.0;     // the model's bounding radius
  double fovYDeg = 40.0;

  bool operator==(const OrbitCamera&) const = default;
};

struct CameraMatrices {
  glm::mat4 view;
  glm::mat4 proj;
  glm::mat4 viewProj;
  glm::mat4 invViewProj;
  glm::vec3 eye;
};

// Distance, in bounding radii, at which the bounding sphere fills the view with a small margin.
double framingDistance(double fovYDeg, double aspect);

// The camera for a scene: target its bounds centre, radius its bounding radius.
OrbitCamera defaultCamera(const Scene& scene);

// The orbit camera that sees what a camera of the file sees: the same eye, view direction and vertical field of
// view, aimed at the point of its view ray nearest the scene's centre (the orbit's target; a radius ahead when the
// centre is behind it). What an orbit camera cannot hold goes to `note` (empty when nothing): a roll about the view
// direction (the orbit keeps +Y up), an orthographic lens (drawn as a perspective one whose view at the target
// has the orthographic view's height).
OrbitCamera orbitFromSceneCamera(const SceneCamera& c, const Scene& scene, std::string* note = nullptr);

// Always finite: pitch is clamped, the distance kept in [1e-3, 1e6] radii, the aspect ratio made
// positive; near/far planes follow the distance. Vulkan clip space (y down, depth 0..1).
CameraMatrices cameraMatrices(const OrbitCamera& cam, int width, int height);

}  // namespace diffenv
