// settings_test.cpp — settings JSON round trip, bad files and fields, atomic save, flag overrides.
#include "app/cli/settings.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli/scene_options.h"
#include "renderer/core/result.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;

fs::path tempDir() {
  fs::path d = fs::temp_directory_path() / ("diffenv-settings-test-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

TEST(ViewerSettings, RoundTripsEveryField) {
  ViewerSettings s;
  s.shading.roughnessMode = RoughnessMode::Checker;
  s.shading.uniformRoughness = 0.3f;
  s.shading.checkerA = 0.1f;
  s.shading.checkerB = 0.9f;
  s.shading.checkerScale = 3.0f;
  s.shading.method = 2;
  s.shading.samples = 64;
  s.shading.seed = 9;
  s.shading.background = false;
  s.shading.luminanceClamp = 100.0f;
  s.shading.envRotationDeg = -37.5f;
  s.shading.normalMaps = false;
  s.shading.tint = DE_TINT_BASECOLOR;
  s.display.exposureEv = -1.25f;
  s.display.tonemap = DE_TONEMAP_AGX;
  s.accumulate = false;
  s.previewScale = 0.75f;
  s.budget = FrameBudget{false, 50.0f, true};
  s.showPanel = false;
  s.model = "/m.glb";
  s.env = "/e.hdr";
  s.windowWidth = 640;
  s.windowHeight = 480;
  std::string problems;
  ViewerSettings r = settingsFromJson(nlohmann::json::parse(settingsToJson(s).dump()), ViewerSettings{}, &problems);
  EXPECT_TRUE(problems.empty()) << problems;
  EXPECT_EQ(settingsToJson(r), settingsToJson(s));
  EXPECT_EQ(r.shading.roughnessMode, RoughnessMode::Checker);
  EXPECT_EQ(r.shading.checkerB, 0.9f);
  EXPECT_EQ(r.display.tonemap, DE_TONEMAP_AGX);
  EXPECT_EQ(r.shading.envRotationDeg, -37.5f);
  EXPECT_EQ(r.budget, s.budget);
  EXPECT_FALSE(r.shading.normalMaps);
  EXPECT_EQ(r.shading.tint, DE_TINT_BASECOLOR);
  EXPECT_EQ(settingsToJson(s)["tint"], "basecolor");
}

TEST(ViewerSettings, EnvironmentRotationIsWrappedAndChecked) {
  std::string problems;
  ViewerSettings r = settingsFromJson(nlohmann::json{{"envRotation", 450.0}}, ViewerSettings{}, &problems);
  EXPECT_TRUE(problems.empty()) << problems;
  EXPECT_EQ(r.shading.envRotationDeg, 90.0f);  // shown and saved in (-180, 180]
  for (const nlohmann::json& bad : {nlohmann::json("90"), nlohmann::json(2e9), nlohmann::json(nullptr)}) {
    problems.clear();
    r = settingsFromJson(nlohmann::json{{"envRotation", bad}}, ViewerSettings{}, &problems);
    EXPECT_NE(problems.find("envRotation"), std::string::npos) << bad.dump();
    EXPECT_EQ(r.shading.envRotationDeg, 0.0f);
  }
  SceneOptions flags;
  flags.envRotation = -270.0;
  ViewerSettings saved;
  saved.shading.envRotationDeg = 10.0f;
  EXPECT_EQ(applyFlags(saved, flags, {}).shading.envRotationDeg, 10.0f);  // not given: the saved one
  EXPECT_EQ(applyFlags(saved, flags, {"--env-rotation"}).shading.envRotationDeg, 90.0f);
  flags.envRotation = std::nan("");
  EXPECT_THROW(applyFlags(saved, flags, {"--env-rotation"}), InputError);
}

TEST(ViewerSettings, FrameBudgetFieldsAreCheckedAndMethodPins) {
  std::string problems;
  ViewerSettings r = settingsFromJson(nlohmann::json::parse(R"({"frameTargetMs": 1, "frameBudget": "yes"})"),
                                      ViewerSettings{}, &problems);
  EXPECT_NE(problems.find("frameTargetMs"), std::string::npos);
  EXPECT_NE(problems.find("frameBudget"), std::string::npos);
  EXPECT_EQ(r.budget, FrameBudget{});
  SceneOptions flags;
  flags.method = "stratified";
  EXPECT_FALSE(applyFlags(ViewerSettings{}, flags, {}).budget.pinEstimator);
  EXPECT_TRUE(applyFlags(ViewerSettings{}, flags, {"--method"}).budget.pinEstimator) << "--method pins the estimator";
}

// The panel's "normal maps" checkbox and tint choice: defaults, bad values skipped and named, flags override.
TEST(ViewerSettings, NormalMapsAndTint) {
  const nlohmann::json defaults = settingsToJson(ViewerSettings{});
  EXPECT_EQ(defaults["normalMaps"], true);
  EXPECT_EQ(defaults["tint"], "none");
  std::string problems;
  ViewerSettings r =
      settingsFromJson(nlohmann::json::parse(R"({"normalMaps": "yes", "tint": "red"})"), ViewerSettings{}, &problems);
  EXPECT_NE(problems.find("normalMaps"), std::string::npos);
  EXPECT_NE(problems.find("tint"), std::string::npos);
  EXPECT_TRUE(r.shading.normalMaps);
  EXPECT_EQ(r.shading.tint, DE_TINT_NONE);
  ViewerSettings saved;
  saved.shading.normalMaps = false;
  saved.shading.tint = DE_TINT_BASECOLOR;
  SceneOptions flags;  // parsed defaults, not given: the saved choice stays
  r = applyFlags(saved, flags, {});
  EXPECT_FALSE(r.shading.normalMaps);
  EXPECT_EQ(r.shading.tint, DE_TINT_BASECOLOR);
  flags.tint = "none";
  r = applyFlags(saved, flags, {"--tint"});
  EXPECT_EQ(r.shading.tint, DE_TINT_NONE);
  flags.noNormalMaps = true;
  saved.shading.normalMaps = true;
  r = applyFlags(saved, flags, {"--no-normal-maps"});
  EXPECT_FALSE(r.shading.normalMaps);
  flags.tint = "gold";
  EXPECT_THROW(applyFlags(saved, flags, {"--tint"}), InputError);
}

TEST(ViewerSettings, FloatsAreWrittenShort) {
  ViewerSettings s;
  s.shading.checkerB = 0.6f;
  EXPECT_EQ(settingsToJson(s)["checkerB"].dump(), "0.6");
}

TEST(ViewerSettings, BadFieldsAreSkippedAndNamed) {
  auto j = nlohmann::json::parse(
      R"({"roughness": 2, "samples": "many", "method": "magic", "exposure": 1.5, "tonemap": "clamp"})");
  std::string problems;
  ViewerSettings r = settingsFromJson(j, ViewerSettings{}, &problems);
  EXPECT_NE(problems.find("roughness"), std::string::npos);
  EXPECT_NE(problems.find("samples"), std::string::npos);
  EXPECT_NE(problems.find("method"), std::string::npos);
  EXPECT_EQ(r.shading.uniformRoughness, ViewerSettings{}.shading.uniformRoughness);
  EXPECT_EQ(r.display.exposureEv, 1.5f);
  EXPECT_EQ(r.display.tonemap, DE_TONEMAP_CLAMP);
}

TEST(ViewerSettings, MissingCorruptAndNonObjectFiles) {
  fs::path d = tempDir();
  std::string warning;
  EXPECT_FALSE(loadSettingsFile((d / "none.json").string(), &warning));
  EXPECT_TRUE(warning.empty());
  for (const char* text : {"{broken", "[1, 2]", "", "\xff\xfe"}) {
    writeText(d / "bad.json", text);
    warning.clear();
    EXPECT_FALSE(loadSettingsFile((d / "bad.json").string(), &warning)) << text;
    EXPECT_NE(warning.find("bad.json"), std::string::npos);
    EXPECT_EQ(warning.find('\n'), std::string::npos);
  }
  fs::remove_all(d);
}

TEST(ViewerSettings, SaveIsAtomicAndCreatesTheFolder) {
  fs::path d = tempDir();
  fs::path p = d / "sub" / "viewer.json";
  ViewerSettings s;
  s.shading.samples = 33;
  EXPECT_EQ(saveSettingsFile(p.string(), s), "");
  std::string warning;
  auto r = loadSettingsFile(p.string(), &warning);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->shading.samples, 33u);
  int files = 0;
  for (const auto& e : fs::directory_iterator(p.parent_path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1);  // no temporary left
  fs::remove_all(d);
}

TEST(ViewerSettings, FlagsOverrideOnlyWhatWasGiven) {
  ViewerSettings saved;
  saved.shading.samples = 99;
  saved.display.exposureEv = 2.0f;
  saved.model = "/saved.glb";
  SceneOptions flags;
  flags.roughness = 0.8f;
  flags.samples = 4;  // parsed but not given: must not override
  ViewerSettings r = applyFlags(saved, flags, {"--roughness"});
  EXPECT_EQ(r.shading.roughnessMode, RoughnessMode::Uniform);
  EXPECT_FLOAT_EQ(r.shading.uniformRoughness, 0.8f);
  EXPECT_EQ(r.shading.samples, 99u);
  EXPECT_EQ(r.display.exposureEv, 2.0f);
  EXPECT_EQ(r.model, "/saved.glb");
  flags.scene = "sphere";
  flags.size = "320x200";
  r = applyFlags(saved, flags, {"scene", "--size", "--samples"});
  EXPECT_EQ(r.model, "sphere");
  EXPECT_EQ(r.windowWidth, 320);
  EXPECT_EQ(r.shading.samples, 4u);
}

TEST(ViewerSettings, BadFlagValuesThrow) {
  SceneOptions flags;
  flags.roughness = 1.5f;
  EXPECT_THROW(applyFlags(ViewerSettings{}, flags, {"--roughness"}), InputError);
  SceneOptions size;
  size.size = "big";
  EXPECT_THROW(applyFlags(ViewerSettings{}, size, {"--size"}), InputError);
}

}  // namespace
}  // namespace diffenv
