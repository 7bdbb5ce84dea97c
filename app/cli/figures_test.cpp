// figures_test.cpp — the named scenes: geometry, defaults that flags override, labels, framing.
#include "app/cli/figures.h"

#include <set>

#include <gtest/gtest.h>

#include "renderer/core/result.h"

namespace diffenv {
namespace {

auto givenSet(std::set<std::string> s) {
  return [s](const std::string& flag) { return s.count(flag) > 0; };
}

TEST(Figures, Figure6IsFiveSpheresFromZeroToPointEight) {
  Scene s = makeNamedScene("figure6");
  ASSERT_EQ(s.primitives.size(), 5u);
  ASSERT_EQ(s.materials.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_FLOAT_EQ(s.materials[i].roughnessFactor, 0.2f * i);
    EXPECT_EQ(s.primitives[i].material, i);
    if (i) { EXPECT_GT(s.primitives[i].bounds.center().x, s.primitives[i - 1].bounds.center().x + 2.0f); }
  }
  EXPECT_TRUE(isNamedScene("figure5"));
  EXPECT_FALSE(isNamedScene("sphere"));
  EXPECT_THROW(makeNamedScene("figure7"), InputError);
  EXPECT_EQ(loadSceneOption("figure5").primitives.size(), 1u);
}

TEST(Figures, Figure5DefaultsGiveWayToFlags) {
  SceneOptions o;
  o.scene = "figure5";
  applyNamedSceneDefaults(o, givenSet({}));
  EXPECT_EQ(o.env, "courtyard");
  EXPECT_EQ(o.checker, "0,0.55");
  EXPECT_EQ(o.checkerScale, 8.0f);
  EXPECT_EQ(shadingFrom(o).roughnessMode, RoughnessMode::Checker);
  EXPECT_TRUE(o.implied.count("--env") && o.implied.count("--checker"));

  SceneOptions u;
  u.scene = "figure5";
  u.env = "builtin";
  u.roughness = 0.3f;
  applyNamedSceneDefaults(u, givenSet({"--env", "--roughness"}));
  EXPECT_EQ(u.env, "builtin");
  EXPECT_TRUE(u.checker.empty());
  EXPECT_EQ(shadingFrom(u).roughnessMode, RoughnessMode::Uniform);

  SceneOptions plain;  // not a named scene: untouched
  applyNamedSceneDefaults(plain, givenSet({}));
  EXPECT_TRUE(plain.env.empty());
  EXPECT_TRUE(plain.implied.empty());
}

TEST(Figures, Figure6LabelsAndFraming) {
  SceneOptions o;
  o.scene = "figure6";
  applyNamedSceneDefaults(o, givenSet({}));
  EXPECT_EQ(o.size, "1000x260");
  EXPECT_EQ(*o.roughnessSource, RoughnessMode::Material);
  std::vector<FigureLabel> labels = figureLabels(o);
  ASSERT_EQ(labels.size(), 5u);
  EXPECT_EQ(labels[0].text, "t = 0.0");
  EXPECT_EQ(labels[4].text, "t = 0.8");

  // Every label lands inside the default image, below its sphere's centre, left to right.
  Scene scene = makeNamedScene("figure6");
  OrbitCamera cam = cameraFrom(o, scene, 1000.0 / 260.0);
  CameraMatrices m = cameraMatrices(cam, 1000, 260);
  double lastX = -1.0;
  for (size_t i = 0; i < labels.size(); ++i) {
    glm::dvec2 px, centre;
    ASSERT_TRUE(projectToPixel(m, labels[i].anchor, 1000, 260, px));
    ASSERT_TRUE(projectToPixel(m, scene.primitives[i].bounds.center(), 1000, 260, centre));
    EXPECT_GT(px.x, lastX);
    EXPECT_GT(px.y, centre.y + 50.0);
    EXPECT_LT(px.y, 260.0 - 26.0);
    EXPECT_GT(px.x, 40.0);
    EXPECT_LT(px.x, 960.0);
    lastX = px.x;
  }
  // A wider-than-tall window frames the row from further away.
  EXPECT_GT(fitDistance(o, cam, 16.0 / 9.0), fitDistance(o, cam, 1000.0 / 260.0));

  SceneOptions uniform = o;
  uniform.roughness = 0.5f;
  EXPECT_TRUE(figureLabels(uniform).empty());

  // Another model in the viewer does not inherit figure6's lens.
  SceneOptions other = sceneOptionsFor(o, "sphere");
  EXPECT_EQ(other.fovYDeg, 0.0);
  EXPECT_TRUE(other.camera.empty());
  EXPECT_EQ(sceneOptionsFor(o, "figure6").fovYDeg, o.fovYDeg);
}

}  // namespace
}  // namespace diffenv
