// compat_test.cpp — files written by diffenv 0.1.0 (tests/data/compat: a viewer settings file, a screenshot
// recipe, a timeline with every field and the timeline shipped then) load unchanged and give the values they
// gave then (tests/data/compat/expected.json; tests/cli/compat_test.sh renders them).
#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli/recipe.h"
#include "app/cli/settings.h"
#include "app/demo/layout.h"
#include "app/demo/timeline.h"

namespace diffenv {
namespace {

using nlohmann::json;

const std::string kDir = std::string(DIFFENV_TEST_DATA_DIR) + "/compat/";

json expected(const std::string& key) {
  std::ifstream f(kDir + "expected.json");
  return json::parse(f).at(key);
}

// A float as expected.json writes it: the shortest decimal that reads back as the same float.
float asFloat(const json& v) { return float(v.get<double>()); }

// What the renderer gets (expected.json's shading arrays: roughnessMode, uniformRoughness, checkerA, checkerB,
// checkerScale, method, samples, seed, background, luminanceClamp, envRotationDeg, normalMaps, tint). The
// roughness values that the roughness source does not use are compared only when `all`.
void expectShading(const ShadingSettings& s, const json& e, bool all, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(int(s.roughnessMode), e[0].get<int>());
  if (all || s.roughnessMode == RoughnessMode::Uniform) { EXPECT_EQ(s.uniformRoughness, asFloat(e[1])); }
  if (all || s.roughnessMode == RoughnessMode::Checker) {
    EXPECT_EQ(s.checkerA, asFloat(e[2]));
    EXPECT_EQ(s.checkerB, asFloat(e[3]));
  }
  EXPECT_EQ(s.checkerScale, asFloat(e[4]));
  EXPECT_EQ(s.method, e[5].get<uint32_t>());
  EXPECT_EQ(s.samples, e[6].get<uint32_t>());
  EXPECT_EQ(s.seed, e[7].get<uint32_t>());
  EXPECT_EQ(s.background, e[8].get<bool>());
  EXPECT_EQ(s.luminanceClamp, asFloat(e[9]));
  EXPECT_EQ(s.envRotationDeg, asFloat(e[10]));
  EXPECT_EQ(s.normalMaps, e[11].get<bool>());
  EXPECT_EQ(s.tint, e[12].get<uint32_t>());
}

TEST(Compat, ViewerSettingsFileOf010) {
  std::string warning;
  std::optional<ViewerSettings> s = loadSettingsFile(kDir + "viewer.json", &warning);
  ASSERT_TRUE(s);
  EXPECT_EQ(warning, "");
  const json want = expected("viewer"), got = settingsToJson(*s);
  for (auto it = want.begin(); it != want.end(); ++it) EXPECT_EQ(got.at(it.key()), it.value()) << it.key();
  expectShading(s->shading, expected("viewerShading"), true, "viewer.json");
}

// render --settings FILE: what the render gets from the file (no flags given).
struct RenderInputs {
  SceneOptions scene;
  uint32_t frames = 1;
  std::optional<OrbitCamera> camera;
};
RenderInputs renderInputs(const std::string& file) {
  RenderInputs in;
  in.scene.values.windowWidth = 800, in.scene.values.windowHeight = 600;  // render's default size
  applyRecipe(loadRecipe(file), {}, in.scene, in.frames, in.camera);
  return in;
}

void expectRender(const std::string& name) {
  SCOPED_TRACE(name);
  const json e = expected("render:" + name);
  const RenderInputs in = renderInputs(kDir + name);
  const ViewerSettings& v = in.scene.values;
  EXPECT_EQ(v.model, e.at("scene"));
  EXPECT_EQ(v.env, e.at("env"));
  EXPECT_EQ(std::to_string(v.windowWidth) + "x" + std::to_string(v.windowHeight), e.at("size"));
  EXPECT_EQ(in.frames, e.at("frames").get<uint32_t>());
  expectShading(v.shading, e.at("shading"), false, name);
  const DisplaySettings& d = v.display;
  EXPECT_EQ(d.exposureEv, asFloat(e.at("exposure")));
  EXPECT_EQ(d.tonemap, e.at("tonemap").get<uint32_t>());
  ASSERT_EQ(in.camera.has_value(), e.contains("camera"));
  if (in.camera) {
    const json& c = e.at("camera");
    EXPECT_EQ(in.camera->yawDeg, c.at("yawDeg").get<double>());
    EXPECT_EQ(in.camera->pitchDeg, c.at("pitchDeg").get<double>());
    EXPECT_EQ(in.camera->distance, c.at("distance").get<double>());
    EXPECT_EQ(in.camera->radius, c.at("radius").get<double>());
    EXPECT_EQ(in.camera->fovYDeg, c.at("fovYDeg").get<double>());
    for (int i = 0; i < 3; ++i) EXPECT_EQ(in.camera->target[i], c.at("target")[i].get<double>());
  }
  ASSERT_EQ(in.scene.split.has_value(), e.contains("split"));
  if (in.scene.split) {
    EXPECT_EQ(in.scene.split->first, e.at("split")[0].get<uint32_t>());
    EXPECT_EQ(in.scene.split->second, asFloat(e.at("split")[1]));
  }
}

TEST(Compat, ScreenshotRecipeOf010) { expectRender("recipe.json"); }
TEST(Compat, ViewerSettingsFileAsRenderSettingsOf010) { expectRender("viewer.json"); }

void expectTimeline(const std::string& name) {
  SCOPED_TRACE(name);
  const json e = expected("timeline:" + name);
  const DemoTimeline tl = loadTimeline(kDir + name);
  EXPECT_EQ(tl.duration(), e.at("duration").get<double>());
  EXPECT_EQ(tl.orbitPerLoop(), e.at("orbitPerLoop").get<double>());
  EXPECT_EQ(tl.defaults.shading.seed, e.at("seed").get<uint32_t>());
  EXPECT_EQ(tl.segments.size(), e.at("segments").get<size_t>());
  // The environments and the base shading the expected frames were evaluated with.
  const std::vector<KnownEnv> envs{
      {"builtin", "builtin"}, {"courtyard", "/x/courtyard.exr"}, {"studio", "/x/studio.exr"}};
  ShadingSettings base;
  base.envRotationDeg = 10.0f;
  base.luminanceClamp = 3.0f;
  // Each: time, segment, loop, caption, environment, yaw, shading, applyDemoShading(base, shading), stats line.
  for (const json& x : e.at("frames")) {
    const double t = x[0].get<double>();
    SCOPED_TRACE("t = " + std::to_string(t));
    const DemoFrame fr = evaluateTimeline(tl, envs, "", t);
    EXPECT_EQ(fr.segment, x[1].get<int>());
    EXPECT_EQ(fr.loop, x[2].get<int>());
    EXPECT_EQ(fr.caption, x[3].get<std::string>());
    EXPECT_EQ(fr.env.name, x[4].get<std::string>());
    EXPECT_EQ(fr.yawDeg, x[5].get<double>());
    expectShading(fr.shading, x[6], true, "timeline");
    expectShading(applyDemoShading(base, fr.shading), x[7], true, "applied");
    EXPECT_EQ(demoCaption(fr, 30.0, 2).stats, x[8].get<std::string>());
  }
}

TEST(Compat, TimelineWithEveryFieldOf010) { expectTimeline("timeline.json"); }
TEST(Compat, ShippedTimelineOf010) { expectTimeline("shipped-timeline.json"); }

}  // namespace
}  // namespace diffenv
