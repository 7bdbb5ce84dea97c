// timeline_compat_test.cpp — timelines written for diffenv 0.1.0 (tests/data/compat: one with every field,
// and the shipped one of that version) load unchanged and play the same frames (tests/data/compat/expected.json).
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/demo/layout.h"
#include "app/demo/timeline.h"

namespace diffenv {
namespace {

using nlohmann::json;

const std::string kDir = std::string(DIFFENV_TEST_DATA_DIR) + "/compat/";

float asFloat(const json& v) { return float(v.get<double>()); }

// expected.json's shading arrays: roughnessMode, uniformRoughness, checkerA, checkerB, checkerScale, method,
// samples, seed, background, luminanceClamp, envRotationDeg, normalMaps, tint.
void expectShading(const ShadingSettings& s, const json& e) {
  EXPECT_EQ(int(s.roughnessMode), e[0].get<int>());
  EXPECT_EQ(s.uniformRoughness, asFloat(e[1]));
  EXPECT_EQ(s.checkerA, asFloat(e[2]));
  EXPECT_EQ(s.checkerB, asFloat(e[3]));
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

void expectTimeline(const std::string& name) {
  SCOPED_TRACE(name);
  std::ifstream f(kDir + "expected.json");
  const json e = json::parse(f).at("timeline:" + name);
  const DemoTimeline tl = loadTimeline(kDir + name);
  EXPECT_EQ(tl.duration(), e.at("duration").get<double>());
  EXPECT_EQ(tl.orbitPerLoop(), e.at("orbitPerLoop").get<double>());
  EXPECT_EQ(tl.seed, e.at("seed").get<uint32_t>());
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
    expectShading(fr.shading, x[6]);
    expectShading(applyDemoShading(base, fr.shading), x[7]);
    EXPECT_EQ(demoCaption(fr, 30.0, 2).stats, x[8].get<std::string>());
  }
}

TEST(TimelineCompat, EveryFieldOf010) { expectTimeline("timeline.json"); }
TEST(TimelineCompat, ShippedTimelineOf010) { expectTimeline("shipped-timeline.json"); }

}  // namespace
}  // namespace diffenv
