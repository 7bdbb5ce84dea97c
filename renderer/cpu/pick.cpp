// pick.cpp — the shading point under one pixel, for the viewer's cone view (same path as reference.cpp).
#include "renderer/cpu/pick.h"

#include "renderer/core/shading.h"
#include "renderer/cpu/reference.h"

namespace diffenv {

namespace sh = shading;

PixelShading shadePixel(const Scene& scene, const Bvh& bvh, const CameraMatrices& camera, int width, int height, int px,
                        int py, const ShadingSettings& shading) {
  PixelShading out;
  const glm::dmat4 inv(camera.invViewProj);
  const glm::dvec3 eye(camera.eye);
  const glm::dvec2 ndc((px + 0.5) / width * 2.0 - 1.0, (py + 0.5) / height * 2.0 - 1.0);
  const glm::dvec4 nearH = inv * glm::dvec4(ndc, 0.0, 1.0), farH = inv * glm::dvec4(ndc, 1.0, 1.0);
  const glm::dvec3 nearP = glm::dvec3(nearH) / nearH.w, farP = glm::dvec3(farH) / farH.w;
  const glm::dvec3 dir = glm::normalize(farP - nearP);
  out.ray = dir;
  const RayQuery ray{eye, dir, glm::dot(nearP - eye, dir), glm::dot(farP - eye, dir), true};
  const BvhHit hit = bvh.closestHit(ray);
  if (!hit.hit()) return out;
  const Primitive& prim = scene.primitives[hit.primitive];
  const SurfacePoint sp = interpolateHit(prim, uint32_t(hit.triangle), hit.b1, hit.b2);
  // What PixelTracer::trace in reference.cpp does, with the same shadingPoint (normal maps included).
  const glm::dvec3 v = glm::normalize(sp.position - eye);
  const ShadingPoint p = shadingPoint(scene, prim, sp, hit.frontFace, v, shading);
  // shadeDiffused's first lines: n and v into the map's frame (envFromWorld), then the reflection.
  const glm::dvec2 rot = envRotationCosSin(shading.envRotationDeg);
  out.hit = true;
  out.position = sp.position;
  out.view = sh::envFromWorld(v, rot);
  out.roughness = p.t;
  out.normal = sh::faceViewer(sh::envFromWorld(p.n, rot), out.view);
  out.reflection = sh::reflectRay(out.view, out.normal);
  out.axis = out.roughness <= 0.0 ? out.reflection : sh::coneAxis(out.normal, out.reflection, out.roughness);
  out.halfAngle = sh::coneHalfAngle(out.roughness);
  return out;
}

}  // namespace diffenv
