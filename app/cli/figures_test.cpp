// figures_test.cpp — the named scenes: geometry, defaults that flags override, labels, framing.
#include "app/cli/figures.h"

#include <algorithm>
#include <set>

#include <gtest/gtest.h>

#include "app/cli/settings_table.h"
#include "renderer/core/result.h"

namespace diffenv {
namespace {

auto givenSet(std::set<std::string> s) {
  return [s](const std::string& flag) { return s.count(flag) > 0; };
}

// The render command's scene flags after parsing `args` (the named scene's defaults applied by the parse).
SceneOptions parsed(std::vector<std::string> args) {
  CLI::App app;
  SceneOptions o;
  addSceneOptions(app, o, kRender);
  std::reverse(args.begin(), args.end());  // CLI11 takes them last first
  app.parse(args);
  return o;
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
  const SceneOptions o = parsed({"--scene", "figure5"});
  EXPECT_EQ(o.values.model, "figure5");
  EXPECT_EQ(o.values.env, "courtyard");
  EXPECT_EQ(o.values.shading.checkerA, 0.0f);
  EXPECT_EQ(o.values.shading.checkerB, 0.55f);
  EXPECT_EQ(o.values.shading.checkerScale, 8.0f);
  EXPECT_EQ(o.values.shading.samples, 512u);  // a one-frame render
  EXPECT_EQ(o.values.shading.roughnessMode, RoughnessMode::Checker);
  EXPECT_TRUE(o.implied.count("--env") && o.implied.count("--checker"));

  const SceneOptions u = parsed({"figure5", "--env", "builtin", "--roughness", "0.3", "--samples", "4"});
  EXPECT_EQ(u.values.env, "builtin");
  EXPECT_EQ(u.values.shading.roughnessMode, RoughnessMode::Uniform);
  EXPECT_EQ(u.values.shading.uniformRoughness, 0.3f);
  EXPECT_EQ(u.values.shading.samples, 4u);
  EXPECT_FALSE(u.implied.count("--checker"));

  const SceneOptions plain = parsed({});  // not a named scene: untouched
  EXPECT_TRUE(plain.values.env.empty());
  EXPECT_TRUE(plain.implied.empty());
  EXPECT_EQ(plain.values.windowWidth, 800);  // render's default size
  EXPECT_EQ(plain.values.windowHeight, 600);
  EXPECT_THROW(parsed({"figure5", "--scene", "figure6"}), CLI::ValidationError);  // the scene twice
}

TEST(Figures, Figure6LabelsAndFraming) {
  SceneOptions o;
  o.values.model = "figure6";
  applyNamedSceneDefaults(o, givenSet({}));
  EXPECT_EQ(o.values.windowWidth, 1000);
  EXPECT_EQ(o.values.windowHeight, 260);
  EXPECT_FALSE(o.implied.count("--size"));  // the viewer keeps its window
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

  EXPECT_TRUE(figureLabels(parsed({"figure6", "--roughness", "0.5"})).empty());
  EXPECT_EQ(figureLabels(parsed({"figure6"})).size(), 5u);
  EXPECT_EQ(parsed({"figure6", "--size", "500x130"}).values.windowWidth, 500);

  // Another model in the viewer does not inherit figure6's lens.
  SceneOptions other = sceneOptionsFor(o, "sphere");
  EXPECT_EQ(other.fovYDeg, 0.0);
  EXPECT_TRUE(other.camera.empty());
  EXPECT_EQ(sceneOptionsFor(o, "figure6").fovYDeg, o.fovYDeg);
}

}  // namespace
}  // namespace diffenv
