// settings_test.cpp — the viewer's settings file: round trip, bad files and fields, atomic save, the flags
// over it (the table's rows one by one: settings_table_test.cpp).
#include "app/cli/settings.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli/scene_options.h"
#include "app/cli/settings_table.h"
#include "renderer/core/result.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path tempDir() {
  fs::path d = fs::temp_directory_path() / ("diffenv-settings-test-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

void writeText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// The viewer's command line: its flags' values and which were given.
struct Flags {
  SceneOptions o;
  std::set<std::string> given;
};
Flags viewerFlags(std::vector<std::string> args) {
  CLI::App app;
  Flags f;
  addSceneOptions(app, f.o, kViewer);
  std::reverse(args.begin(), args.end());
  app.parse(args);
  f.given = givenSceneFlags(app);
  return f;
}
ViewerSettings over(const ViewerSettings& saved, std::vector<std::string> args) {
  const Flags f = viewerFlags(std::move(args));
  return applyFlags(saved, f.o, f.given);
}

std::string problemKeys(const std::vector<SettingProblem>& p) {
  std::string out;
  for (const SettingProblem& x : p) out += (out.empty() ? "" : ", ") + x.field;
  return out;
}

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
  s.views = ViewSettings{true, DE_METHOD_PREFILTERED, 0.3f, true, true, 0.4f, 0.125f, 6};
  std::vector<SettingProblem> problems;
  ViewerSettings r = settingsFromJson(json::parse(settingsToJson(s).dump()), ViewerSettings{}, &problems);
  EXPECT_TRUE(problems.empty()) << problemKeys(problems);
  EXPECT_EQ(settingsToJson(r), settingsToJson(s));
  EXPECT_EQ(r.shading, s.shading);
  EXPECT_EQ(r.display, s.display);
  EXPECT_EQ(r.budget, s.budget);
  EXPECT_EQ(r.views, s.views);
  EXPECT_EQ(settingsToJson(s)["tint"], "basecolor");
  EXPECT_EQ(settingsToJson(s)["splitMethod"], "prefiltered");
  EXPECT_EQ(settingsToJson(s)["version"], 1);
}

TEST(ViewerSettings, EnvironmentRotationIsWrappedAndChecked) {
  std::vector<SettingProblem> problems;
  ViewerSettings r = settingsFromJson(json{{"envRotation", 450.0}}, ViewerSettings{}, &problems);
  EXPECT_TRUE(problems.empty());
  EXPECT_EQ(r.shading.envRotationDeg, 90.0f);  // shown and saved in (-180, 180]
  for (const json& bad : {json("90"), json(2e9), json(nullptr), json(true)}) {
    r = settingsFromJson(json{{"envRotation", bad}}, ViewerSettings{}, &problems);
    ASSERT_EQ(problems.size(), 1u) << bad.dump();
    EXPECT_EQ(problems[0].field, "envRotation");
    EXPECT_EQ(problems[0].what, "must be a number in [-1e6, 1e6]");
    EXPECT_EQ(r.shading.envRotationDeg, 0.0f);
  }
  ViewerSettings saved;
  saved.shading.envRotationDeg = 10.0f;
  EXPECT_EQ(over(saved, {}).shading.envRotationDeg, 10.0f);  // not given: the saved one
  EXPECT_EQ(over(saved, {"--env-rotation", "-270"}).shading.envRotationDeg, 90.0f);
  EXPECT_EQ(over(saved, {"--env-rotation", "3600.5"}).shading.envRotationDeg, 0.5f);  // wrapped exactly
  EXPECT_THROW(viewerFlags({"--env-rotation", "nan"}), CLI::ValidationError);
}

TEST(ViewerSettings, FrameBudgetFieldsAreCheckedAndMethodPins) {
  std::vector<SettingProblem> problems;
  ViewerSettings r =
      settingsFromJson(json::parse(R"({"frameTargetMs": 1, "frameBudget": "yes"})"), ViewerSettings{}, &problems);
  EXPECT_EQ(problemKeys(problems), "frameBudget, frameTargetMs");  // in the table's order
  EXPECT_EQ(r.budget, FrameBudget{});
  EXPECT_FALSE(over(ViewerSettings{}, {"--samples", "4"}).budget.pinEstimator);
  EXPECT_TRUE(over(ViewerSettings{}, {"--method", "stratified"}).budget.pinEstimator) << "--method pins the estimator";
  EXPECT_TRUE(over(ViewerSettings{}, {"--pin-estimator"}).budget.pinEstimator);
  EXPECT_FALSE(over(ViewerSettings{}, {"--no-frame-budget"}).budget.enabled);
  EXPECT_FALSE(over(ViewerSettings{}, {"--hide-panel"}).showPanel);
}

// The panel's "normal maps" checkbox and tint choice: defaults, bad values skipped and named, flags override.
TEST(ViewerSettings, NormalMapsAndTint) {
  const json defaults = settingsToJson(ViewerSettings{});
  EXPECT_EQ(defaults["normalMaps"], true);
  EXPECT_EQ(defaults["tint"], "none");
  std::vector<SettingProblem> problems;
  ViewerSettings r =
      settingsFromJson(json::parse(R"({"normalMaps": "yes", "tint": "red"})"), ViewerSettings{}, &problems);
  EXPECT_EQ(problemKeys(problems), "normalMaps, tint");
  EXPECT_TRUE(r.shading.normalMaps);
  EXPECT_EQ(r.shading.tint, DE_TINT_NONE);
  ViewerSettings saved;
  saved.shading.normalMaps = false;
  saved.shading.tint = DE_TINT_BASECOLOR;
  r = over(saved, {});  // not given: the saved choice stays
  EXPECT_FALSE(r.shading.normalMaps);
  EXPECT_EQ(r.shading.tint, DE_TINT_BASECOLOR);
  EXPECT_EQ(over(saved, {"--tint", "none"}).shading.tint, DE_TINT_NONE);
  saved.shading.normalMaps = true;
  EXPECT_FALSE(over(saved, {"--no-normal-maps"}).shading.normalMaps);
  EXPECT_THROW(viewerFlags({"--tint", "gold"}), CLI::ValidationError);
}

TEST(ViewerSettings, FloatsAreWrittenShort) {
  ViewerSettings s;
  s.shading.checkerB = 0.6f;
  s.views.splitPosition = 0.3f;
  EXPECT_EQ(settingsToJson(s)["checkerB"].dump(), "0.6");
  EXPECT_EQ(settingsToJson(s)["splitPosition"].dump(), "0.3");
}

TEST(ViewerSettings, BadFieldsAreSkippedAndNamed) {
  auto j = json::parse(R"({"roughness": 2, "samples": "many", "method": "magic", "exposure": 1.5, "tonemap": "clamp",
                           "splitPosition": 0.99, "errorReduction": 2.5, "coneView": 1, "errorView": true})");
  std::vector<SettingProblem> problems;
  ViewerSettings r = settingsFromJson(j, ViewerSettings{}, &problems);
  EXPECT_EQ(problemKeys(problems), "roughness, method, samples, splitPosition, coneView, errorReduction");
  EXPECT_EQ(problems[0].what, "must be a number in [0, 1]");
  EXPECT_EQ(problems[1].what, "'magic' is not one of paper, stratified, filtered, prefiltered");
  EXPECT_EQ(problems[2].what, "must be a whole number in 1 .. 65536");
  EXPECT_EQ(r.shading.uniformRoughness, ViewerSettings{}.shading.uniformRoughness);
  EXPECT_EQ(r.display.exposureEv, 1.5f);
  EXPECT_EQ(r.display.tonemap, DE_TONEMAP_CLAMP);
  EXPECT_TRUE(r.views.errorView);
  EXPECT_EQ(r.views.errorReduction, ViewSettings{}.errorReduction);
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
  // Bad fields: the rest is used, one line names each as every reader does.
  const std::string p = (d / "fields.json").string();
  writeText(p, R"({"roughness": "high", "samples": 0, "exposure": 2.5})");
  warning.clear();
  std::optional<ViewerSettings> s = loadSettingsFile(p, &warning);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->display.exposureEv, 2.5f);
  EXPECT_EQ(warning, p + ": roughness: must be a number in [0, 1]; samples: must be a whole number in 1 .. 65536 "
                         "(ignoring them)");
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
  ViewerSettings r = over(saved, {"--roughness", "0.8"});
  EXPECT_EQ(r.shading.roughnessMode, RoughnessMode::Uniform);
  EXPECT_FLOAT_EQ(r.shading.uniformRoughness, 0.8f);
  EXPECT_EQ(r.shading.samples, 99u);
  EXPECT_EQ(r.display.exposureEv, 2.0f);
  EXPECT_EQ(r.model, "/saved.glb");
  r = over(saved, {"sphere", "--size", "320x200", "--samples", "4"});
  EXPECT_EQ(r.model, "sphere");
  EXPECT_EQ(r.windowWidth, 320);
  EXPECT_EQ(r.windowHeight, 200);
  EXPECT_EQ(r.shading.samples, 4u);
  r = over(saved, {"--checker", "0.1,0.9"});
  EXPECT_EQ(r.shading.roughnessMode, RoughnessMode::Checker);
  EXPECT_EQ(r.shading.checkerB, 0.9f);
}

TEST(ViewerSettings, BadFlagValuesThrow) {
  EXPECT_THROW(viewerFlags({"--roughness", "1.5"}), CLI::ValidationError);
  EXPECT_THROW(viewerFlags({"--size", "big"}), CLI::ValidationError);
  EXPECT_THROW(viewerFlags({"--roughness", "0.2", "--checker", "0,1"}), CLI::ExcludesError);
}

}  // namespace
}  // namespace diffenv
