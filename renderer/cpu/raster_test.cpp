// raster_test.cpp — the rasterisation rule: pixel centres, the top-left rule, snapping, culling, depth, clipping, grids.
#include "renderer/cpu/raster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/core/camera.h"
#include "renderer/cpu/reference.h"

namespace diffenv {
namespace {

constexpr int kW = 16, kH = 12;

// World (x, y) is window (x, y) exactly (y down), at depth z: clip = (2x/W - 1, 2y/H - 1, z, 1).
glm::mat4 windowMatrix(int w = kW, int h = kH) {
  glm::mat4 m(0.0f);
  m[0][0] = 2.0f / float(w);
  m[1][1] = 2.0f / float(h);
  m[2][2] = 1.0f;
  m[3] = glm::vec4(-1.0f, -1.0f, 0.0f, 1.0f);
  return m;
}

Primitive primitiveOf(const std::vector<glm::vec3>& corners, int material = -1) {
  Primitive p;
  for (const glm::vec3& c : corners) {
    p.indices.push_back(uint32_t(p.vertices.size()));
    p.vertices.push_back(Vertex{c, glm::vec3(0, 0, 1), glm::vec2(0)});
  }
  p.material = material;
  return p;
}

Scene sceneOf(std::vector<Primitive> prims, bool doubleSided = true) {
  Scene s;
  Material m;
  m.doubleSided = doubleSided;
  s.materials.push_back(m);
  for (Primitive& p : prims) {
    if (p.material < 0) p.material = 0;
    s.primitives.push_back(std::move(p));
  }
  return s;
}

std::vector<RasterHit> raster(const Scene& s, int bits = kLavapipeSubPixelBits, int w = kW, int h = kH) {
  return rasterizeScene(s, windowMatrix(w, h), RasterGrid::full(w, h), bits);
}

int coveredCount(const std::vector<RasterHit>& hits) {
  int n = 0;
  for (const RasterHit& h : hits) n += h.hit();
  return n;
}

bool at(const std::vector<RasterHit>& hits, int x, int y, int w = kW) { return hits[size_t(y) * w + x].hit(); }

// A rectangle [x0, x1] x [y0, y1] as two triangles sharing a diagonal.
Primitive rectangle(float x0, float y0, float x1, float y1, float z = 0.5f) {
  return primitiveOf({{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y0, z}, {x1, y1, z}, {x0, y1, z}});
}

TEST(Raster, PixelCentresInsideAreCovered) {
  const auto hits = raster(sceneOf({rectangle(2.0f, 3.0f, 6.0f, 5.0f)}));
  EXPECT_EQ(coveredCount(hits), 4 * 2);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) EXPECT_EQ(at(hits, x, y), x >= 2 && x < 6 && y >= 3 && y < 5) << x << "," << y;
}

TEST(Raster, TopLeftRuleOnCentres) {
  // Edges exactly through pixel centres: the left and top edges keep their centres, the right and bottom
  // ones do not, so a W x H block of centres is covered exactly once.
  const auto hits = raster(sceneOf({rectangle(2.5f, 3.5f, 6.5f, 5.5f)}));
  EXPECT_EQ(coveredCount(hits), 4 * 2);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) EXPECT_EQ(at(hits, x, y), x >= 2 && x < 6 && y >= 3 && y < 5) << x << "," << y;
  // A rectangle of zero width or height covers nothing.
  EXPECT_EQ(coveredCount(raster(sceneOf({rectangle(2.5f, 3.5f, 2.5f, 7.5f)}))), 0);
}

TEST(Raster, SharedEdgesCoverEachCentreOnce) {
  // A fan around a vertex on a pixel centre, with spokes through centres (45 degrees, axis-aligned) and
  // off them: drawn one triangle at a time, every centre inside the fan's outline is covered by exactly one.
  const glm::vec2 c(7.5f, 5.5f);
  std::vector<glm::vec2> rim;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> jitter(-0.3f, 0.3f);
  for (int k = 0; k < 16; ++k) {
    const double a = k * 2.0 * M_PI / 16;
    const float r = k % 2 ? 4.0f : 5.0f;
    glm::vec2 p = c + r * glm::vec2(float(std::cos(a)), float(std::sin(a)));
    if (k % 4 == 0) p = glm::round(p - 0.5f) + 0.5f;  // some rim vertices on centres
    else if (k % 4 == 3) p += glm::vec2(jitter(rng), jitter(rng));
    rim.push_back(p);
  }
  std::vector<int> count(size_t(kW) * kH, 0);
  int total = 0;
  for (int k = 0; k < 16; ++k) {
    const glm::vec2 a = rim[size_t(k)], b = rim[size_t((k + 1) % 16)];
    const auto hits = raster(sceneOf({primitiveOf({{c, 0.5f}, {a, 0.5f}, {b, 0.5f}})}));
    for (size_t i = 0; i < hits.size(); ++i) count[i] += hits[i].hit(), total += hits[i].hit();
  }
  for (int v : count) EXPECT_LE(v, 1);
  EXPECT_GT(total, 40);
  // The whole fan in one draw covers the same pixels.
  std::vector<Primitive> all;
  for (int k = 0; k < 16; ++k)
    all.push_back(primitiveOf({{c, 0.5f}, {rim[size_t(k)], 0.5f}, {rim[size_t((k + 1) % 16)], 0.5f}}));
  const auto hits = raster(sceneOf(std::move(all)));
  for (size_t i = 0; i < hits.size(); ++i) EXPECT_EQ(hits[i].hit(), count[i] == 1);
}

TEST(Raster, VerticesSnapToTheSubPixelGrid) {
  // x = 2.5 + 1/1024 is 2.5 on lavapipe's 1/256 grid: the left edge runs through the centres of column 2,
  // which it keeps. On a 1/1024 grid the edge stays right of those centres and column 2 is left out.
  const float x0 = 2.5f + 1.0f / 1024.0f;
  const Scene s = sceneOf({rectangle(x0, 3.0f, 6.0f, 5.0f)});
  const auto coarse = raster(s, 8), fine = raster(s, 10);
  EXPECT_TRUE(at(coarse, 2, 3));
  EXPECT_TRUE(at(coarse, 2, 4));
  EXPECT_FALSE(at(fine, 2, 3));
  EXPECT_FALSE(at(fine, 2, 4));
  EXPECT_EQ(coveredCount(coarse), 8);
  EXPECT_EQ(coveredCount(fine), 6);
  // A sliver narrower than the grid collapses to nothing; on a finer grid it covers a centre it crosses.
  const Scene sliver = sceneOf(
      {primitiveOf({{1.0f, 4.5f, 0.5f}, {14.0f, 4.5f - 1.0f / 2048.0f, 0.5f}, {14.0f, 4.5f + 1.0f / 4096.0f, 0.5f}})});
  EXPECT_EQ(coveredCount(raster(sliver, 8)), 0);
  EXPECT_GT(coveredCount(raster(sliver, 12)), 0);
}

TEST(Raster, BackFacesOfSingleSidedMaterialsAreCulled) {
  // The two windings of one triangle: one is front-facing (Vulkan's counter-clockwise), the other back.
  const std::vector<glm::vec3> a = {{2, 2, 0.5f}, {9, 2, 0.5f}, {2, 9, 0.5f}};
  const std::vector<glm::vec3> b = {a[0], a[2], a[1]};
  const auto singleA = raster(sceneOf({primitiveOf(a)}, false)), singleB = raster(sceneOf({primitiveOf(b)}, false));
  const auto doubleA = raster(sceneOf({primitiveOf(a)}, true)), doubleB = raster(sceneOf({primitiveOf(b)}, true));
  EXPECT_EQ(coveredCount(doubleA), coveredCount(doubleB));
  EXPECT_GT(coveredCount(doubleA), 10);
  EXPECT_NE(coveredCount(singleA) > 0, coveredCount(singleB) > 0);  // exactly one is culled
  const bool aFront = coveredCount(singleA) > 0;
  EXPECT_EQ(doubleA[size_t(4) * kW + 4].frontFace, aFront);
  EXPECT_EQ(doubleB[size_t(4) * kW + 4].frontFace, !aFront);
  // Vulkan's area a = -1/2 sum(x_i y_i+1 - x_i+1 y_i) in framebuffer coordinates (y down) is -24.5 for a:
  // with VK_FRONT_FACE_COUNTER_CLOCKWISE a negative area is a back face.
  EXPECT_FALSE(aFront);
}

TEST(Raster, NearestDepthWinsAndTheFirstDrawnWinsATie) {
  Scene s = sceneOf({rectangle(1, 1, 10, 10, 0.6f), rectangle(5, 5, 14, 11, 0.3f), rectangle(0, 0, 8, 8, 0.6f)});
  const auto hits = raster(s);
  EXPECT_EQ(hits[size_t(2) * kW + 2].primitive, 0);  // a tie at 0.6: the first drawn
  EXPECT_EQ(hits[size_t(6) * kW + 6].primitive, 1);  // nearer
  EXPECT_EQ(hits[size_t(9) * kW + 12].primitive, 1);
  EXPECT_FLOAT_EQ(hits[size_t(6) * kW + 6].depth, 0.3f);
  // Depth 1 (the far plane) fails VK_COMPARE_OP_LESS against the cleared 1.0.
  EXPECT_EQ(coveredCount(raster(sceneOf({rectangle(1, 1, 10, 10, 1.0f)}))), 0);
}

TEST(Raster, TrianglesAcrossTheNearPlaneAreClipped) {
  // A real camera close to a big ground plane: triangles reach behind the eye. Their coverage is the
  // part in front of the near plane: checked against a ray through each pixel centre (double precision),
  // away from the edges (a margin of 1e-3 pixel, far more than the snap and float rounding).
  Scene s;
  s.materials.push_back(Material{});
  Primitive ground;
  const float e = 50.0f;
  for (glm::vec3 p : {glm::vec3(-e, 0, -e), glm::vec3(-e, 0, e), glm::vec3(e, 0, e), glm::vec3(-e, 0, -e),
                      glm::vec3(e, 0, e), glm::vec3(e, 0, -e)}) {
    ground.indices.push_back(uint32_t(ground.vertices.size()));
    ground.vertices.push_back(Vertex{p, glm::vec3(0, 1, 0), glm::vec2(0)});
  }
  ground.material = 0;
  s.primitives.push_back(ground);
  s.bounds.add(glm::vec3(-1, 0, -1));
  s.bounds.add(glm::vec3(1, 0.5f, 1));
  s.radius = 1.0f;
  OrbitCamera cam = defaultCamera(s);
  cam.pitchDeg = 20.0;
  cam.distance = 0.2;
  const int w = 40, h = 30;
  const CameraMatrices m = cameraMatrices(cam, w, h);
  const auto hits = rasterizeScene(s, m.viewProj, RasterGrid::full(w, h));
  int covered = 0, checked = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const glm::dvec2 ndc((x + 0.5) / w * 2 - 1, (y + 0.5) / h * 2 - 1);
      const glm::dmat4 inv(m.invViewProj);
      glm::dvec4 a = inv * glm::dvec4(ndc, 0, 1), b = inv * glm::dvec4(ndc, 1, 1);
      const glm::dvec3 na = glm::dvec3(a) / a.w, fb = glm::dvec3(b) / b.w;
      // The ground (y = 0) between the near and the far plane along this ray: t in [0, 1] from na to fb.
      const double t = na.y / (na.y - fb.y);
      const bool expect = t > 0.0 && t < 1.0;
      if (std::abs(na.y - fb.y) < 1e-12 || std::abs(t) < 1e-3 || std::abs(t - 1.0) < 1e-3) continue;
      ++checked;
      EXPECT_EQ(hits[size_t(y) * w + x].hit(), expect) << x << "," << y << " t " << t;
      covered += expect;
    }
  EXPECT_GT(checked, w * h / 2);
  EXPECT_GT(covered, 100);
  EXPECT_LT(covered, checked);  // the horizon is in view
}

TEST(Raster, AReducedGridSamplesTheFullFrame) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 17.0f);
  std::vector<Primitive> prims;
  for (int k = 0; k < 40; ++k)
    prims.push_back(primitiveOf({{u(rng), u(rng), 0.5f}, {u(rng), u(rng), 0.4f}, {u(rng), u(rng), 0.3f}}));
  const Scene s = sceneOf(std::move(prims));
  const int w = 16, h = 16;
  const auto full = rasterizeScene(s, windowMatrix(w, h), RasterGrid::full(w, h));
  const RasterGrid g{w, h, 3, 1, 5, 5};
  const auto part = rasterizeScene(s, windowMatrix(w, h), g);
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) {
      const RasterHit& a = part[size_t(j) * g.width + i];
      const RasterHit& b = full[size_t(3 * j + 1) * w + 3 * i + 1];
      EXPECT_EQ(a.primitive, b.primitive) << i << "," << j;
      EXPECT_EQ(a.depth, b.depth);
    }
}

TEST(Raster, ReferenceCoversExactlyTheRasterisedPixels) {
  // renderReference without background: alpha 1 exactly where rasterizeScene finds a hit.
  Scene scene = makeSphereScene(24, 12);
  OrbitCamera cam = defaultCamera(scene);
  const int w = 40, h = 30;
  const CameraMatrices m = cameraMatrices(cam, w, h);
  Environment env;
  env.levels.resize(1);
  env.levels[0].width = 8;
  env.levels[0].height = 4;
  env.levels[0].rgba.assign(8 * 4 * 4, 1.0f);
  ShadingSettings shading;
  shading.background = false;
  shading.roughnessMode = RoughnessMode::Uniform;
  shading.uniformRoughness = 0.0f;
  ReferenceOptions o;
  o.width = w;
  o.height = h;
  o.threads = 2;
  const ImageRGBA img = renderReference(scene, env, m, shading, o);
  const auto hits = rasterizeScene(scene, m.viewProj, RasterGrid::full(w, h));
  int covered = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    EXPECT_EQ(img.rgba[4 * i + 3] > 0.5f, hits[i].hit()) << i;
    covered += hits[i].hit();
  }
  EXPECT_GT(covered, 200);
}

}  // namespace
}  // namespace diffenv
