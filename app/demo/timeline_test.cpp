// timeline_test.cpp — timeline parsing (inheritance, errors that name the field) and evaluation in time.
#include "app/demo/timeline.h"

#include "app/demo/layout.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli/settings_table.h"
#include "renderer/core/result.h"
#include "shading_params.h"

namespace diffenv {
namespace {

using nlohmann::json;

DemoTimeline parse(const char* text) { return parseTimeline(json::parse(text), "t.json"); }

std::string errorOf(const char* text) {
  try {
    parse(text);
  } catch (const InputError& e) { return e.message; }
  return "";
}

const std::vector<KnownEnv> kEnvs{
    {"builtin", "builtin"}, {"courtyard", "/x/courtyard.exr"}, {"studio", "/x/studio.exr"}};

TEST(DemoTimeline, SegmentsInheritWhatTheyDoNotSay) {
  DemoTimeline tl = parse(R"({"seed": 3, "segments": [
      {"duration_s": 2, "method": "stratified", "samples": 8, "roughness": [0, 0.5], "orbit_deg_per_s": 10},
      {"duration_s": 1, "checker": [0, 1]},
      {"duration_s": 1}]})");
  ASSERT_EQ(tl.segments.size(), 3u);
  EXPECT_EQ(tl.defaults.shading.seed, 3u);
  EXPECT_DOUBLE_EQ(tl.duration(), 4.0);
  EXPECT_DOUBLE_EQ(tl.orbitPerLoop(), 40.0);
  const DemoSegment& b = tl.segments[1];
  EXPECT_EQ(b.from.shading.method, uint32_t(DE_METHOD_STRATIFIED));
  EXPECT_EQ(b.to.shading.samples, 8u);
  EXPECT_FLOAT_EQ(b.from.shading.uniformRoughness, 0.5f);  // holds the last end value
  EXPECT_FLOAT_EQ(b.to.shading.uniformRoughness, 0.5f);
  EXPECT_EQ(tl.segments[0].from.shading.uniformRoughness, 0.0f);
  EXPECT_EQ(tl.segments[0].to.shading.uniformRoughness, 0.5f);
  EXPECT_TRUE(b.checker);
  EXPECT_FALSE(tl.segments[2].checker);  // checker does not carry over
}

TEST(DemoTimeline, EvaluatesInterpolationOrbitAndLoops) {
  DemoTimeline tl = parse(R"({"segments": [
      {"duration_s": 2, "roughness": [0, 1], "ease": "linear", "orbit_deg_per_s": 10, "env": "builtin", "samples": 4},
      {"duration_s": 2, "roughness": 0.5, "checker": [0, 1], "checker_mix": [0, 1], "ease": "linear", "orbit_deg_per_s": 0}]})");
  DemoFrame f = evaluateTimeline(tl, kEnvs, "", 1.0);
  EXPECT_EQ(f.segment, 0);
  EXPECT_EQ(f.shading.roughnessMode, RoughnessMode::Uniform);
  EXPECT_NEAR(f.shading.uniformRoughness, 0.5f, 1e-6);
  EXPECT_NEAR(f.yawDeg, 10.0, 1e-9);
  EXPECT_EQ(f.shading.samples, 4u);
  EXPECT_EQ(f.env.name, "builtin");

  f = evaluateTimeline(tl, kEnvs, "", 3.0);  // half way through the checker fade
  EXPECT_EQ(f.segment, 1);
  EXPECT_EQ(f.shading.roughnessMode, RoughnessMode::Checker);
  EXPECT_NEAR(f.shading.checkerA, 0.25f, 1e-6);
  EXPECT_NEAR(f.shading.checkerB, 0.75f, 1e-6);
  EXPECT_NEAR(f.yawDeg, 20.0, 1e-9);

  f = evaluateTimeline(tl, kEnvs, "", 5.0);  // second loop: the orbit carries on
  EXPECT_EQ(f.loop, 1);
  EXPECT_EQ(f.segment, 0);
  EXPECT_NEAR(f.yawDeg, 30.0, 1e-9);
  // Pure: the same time, the same frame.
  DemoFrame a = evaluateTimeline(tl, kEnvs, "", 2.7), b = evaluateTimeline(tl, kEnvs, "", 2.7);
  EXPECT_EQ(a.shading.checkerA, b.shading.checkerA);
  EXPECT_EQ(a.yawDeg, b.yawDeg);
}

TEST(DemoTimeline, SmoothEaseHoldsTheEnds) {
  DemoTimeline tl = parse(R"({"segments": [{"duration_s": 4, "roughness": [0, 1]}]})");
  EXPECT_NEAR(evaluateTimeline(tl, kEnvs, "", 2.0).shading.uniformRoughness, 0.5f, 1e-6);
  EXPECT_LT(evaluateTimeline(tl, kEnvs, "", 0.4).shading.uniformRoughness, 0.1f * 0.5f);
}

TEST(DemoTimeline, EnvironmentsNextMainAndCaptions) {
  DemoTimeline tl = parse(R"({"segments": [
      {"duration_s": 1, "env": "main", "caption": "{env}: t = {t}, {method} {samples}"},
      {"duration_s": 1, "env": "next"},
      {"duration_s": 1},
      {"duration_s": 1, "env": "next"}]})");
  EXPECT_EQ(evaluateTimeline(tl, kEnvs, "", 0.5).env.name, "courtyard");  // main without --env
  EXPECT_EQ(evaluateTimeline(tl, kEnvs, "/x/studio.exr", 0.5).env.name, "studio");
  EXPECT_EQ(evaluateTimeline(tl, kEnvs, "", 0.5).caption, "courtyard: t = 0.25, paper 16");
  // next, next (kept by the segment after it), next: builtin, builtin, courtyard; the next loop goes on.
  EXPECT_EQ(evaluateTimeline(tl, kEnvs, "", 1.5).env.name, "builtin");
  EXPECT_EQ(evaluateTimeline(tl, kEnvs, "", 2.5).env.name, "builtin");
  EXPECT_EQ(evaluateTimeline(tl, kEnvs, "", 3.5).env.name, "courtyard");
  EXPECT_EQ(evaluateTimeline(tl, kEnvs, "", 5.5).env.name, "studio");
  EXPECT_EQ(evaluateTimeline(tl, kEnvs, "", 7.5).env.name, "builtin");
  DemoCaption c = demoCaption(evaluateTimeline(tl, kEnvs, "", 0.5), 29.6, 4);
  EXPECT_EQ(c.stats, "t = 0.25  |  paper  |  16 spp x 4  |  30 fps  |  courtyard");
}

TEST(DemoTimeline, ErrorsNameTheFileAndTheField) {
  EXPECT_EQ(errorOf(R"([1, 2])"), "t.json: the timeline must be a JSON object with a \"segments\" list");
  EXPECT_EQ(errorOf(R"({"segments": []})"), "t.json: segments: must be a non-empty list of segments");
  EXPECT_EQ(errorOf(R"({"segments": [{"duration_s": 0}]})"),
            "t.json: segments[0].duration_s: must be a number in (0, 3600]");
  EXPECT_EQ(errorOf(R"({"segments": [{"duration_s": 1, "samples": 2.5}]})"),
            "t.json: segments[0].samples: must be a whole number in 1 .. 65536");
  EXPECT_EQ(errorOf(R"({"segments": [{"duration_s": 1, "method": 3}]})"),
            "t.json: segments[0].method: must be one of paper, stratified, filtered, prefiltered");
  EXPECT_EQ(errorOf(R"({"seed": -1, "segments": [{"duration_s": 1}]})"),
            "t.json: seed: must be a whole number in 0 .. 4294967295");
  EXPECT_EQ(errorOf(R"({"segments": [{"duration_s": 1, "checker": [0, 2]}]})"),
            "t.json: segments[0].checker: must be A,B, two numbers in [0, 1] or null");
  EXPECT_EQ(errorOf(R"({"segments": [{"duration_s": 1, "ease": "bounce"}]})"),
            "t.json: segments[0].ease: must be \"smooth\" or \"linear\"");
  EXPECT_EQ(errorOf(R"({"segments": [{"duration_s": 1, "checker_mix": [0, 1, 2]}]})"),
            "t.json: segments[0].checker_mix: must be a number or [from, to], each in [0, 1]");
  EXPECT_EQ(errorOf(R"({"version": 2, "segments": [{"duration_s": 1}]})"), "t.json: version: must be 1");
  EXPECT_NE(errorOf(R"({"segmnets": []})").find("t.json: segmnets: unknown field"), std::string::npos);
  EXPECT_EQ(errorOf(R"({"_comment": "ok", "segments": [{"duration_s": 1, "_note": "ok"}]})"), "");
}

// env_rotation_deg: interpolated like roughness, held where the last segment ended, added to the base
// rotation (--env-rotation) by applyDemoShading, and checked.
TEST(DemoTimeline, EnvironmentRotationSweepsAndHolds) {
  DemoTimeline tl = parse(R"({"segments": [
      {"duration_s": 2, "env_rotation_deg": [0, 270], "ease": "linear"},
      {"duration_s": 1}]})");
  EXPECT_NEAR(evaluateTimeline(tl, kEnvs, "", 1.0).shading.envRotationDeg, 135.0f, 1e-4);
  EXPECT_NEAR(evaluateTimeline(tl, kEnvs, "", 2.5).shading.envRotationDeg, -90.0f, 1e-4);  // 270 held, wrapped
  ShadingSettings base;
  base.envRotationDeg = 100.0f;
  EXPECT_NEAR(applyDemoShading(base, evaluateTimeline(tl, kEnvs, "", 1.0).shading).envRotationDeg, -125.0f, 1e-4);
  EXPECT_EQ(applyDemoShading(base, evaluateTimeline(tl, kEnvs, "", 0.0).shading).envRotationDeg, 100.0f);
  EXPECT_NE(errorOf(R"({"segments": [{"duration_s": 1, "env_rotation_deg": "a"}]})")
                .find("t.json: segments[0].env_rotation_deg: must be a number or [from, to]"),
            std::string::npos);
}

// The fields that are settings are read by the table's rows: a bad value reads as it does in a settings file.
TEST(DemoTimeline, SettingFieldsReadAsTheTableSays) {
  int checked = 0;
  for (const Setting* row : timelineSettings()) {
    for (const json& bad : {json("x"), json(-1e9), json(2.5), json(true)}) {
      ViewerSettings s;
      const std::string what = row->read(bad, s);
      if (what.empty()) continue;
      const bool top = row->timeline.where == TimelineField::Top;
      json t = {{"segments", {{{"duration_s", 1}}}}};
      (top ? t : t["segments"][0])[row->timeline.key] = bad;
      const std::string field = top ? row->timeline.key : "segments[0]." + std::string(row->timeline.key);
      std::string error;
      try {
        parseTimeline(t, "t.json");
      } catch (const InputError& e) { error = e.message; }
      const std::string want =
          row->timeline.ramp ? "must be a number or [from, to], each in " : what;  // a ramp says it takes two
      EXPECT_EQ(error.rfind("t.json: " + field + ": " + want, 0), 0u) << error;
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
}

TEST(DemoTimeline, TheShippedTimelineLoads) {
  DemoTimeline tl = loadTimeline(defaultTimelinePath());
  EXPECT_GT(tl.duration(), 30.0);
  bool checker = false, prefiltered = false, next = false;
  for (const DemoSegment& s : tl.segments) {
    checker = checker || s.checker;
    prefiltered = prefiltered || s.from.shading.method == DE_METHOD_PREFILTERED;
    next = next || s.env == "next";
  }
  EXPECT_TRUE(checker && prefiltered && next);
  EXPECT_THROW(loadTimeline("/nonexistent/timeline.json"), InputError);
}

}  // namespace
}  // namespace diffenv
