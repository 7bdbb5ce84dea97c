// recipe_test.cpp — the screenshot recipe: JSON round trip, strict reading (unknown and bad fields named),
// the viewer's settings file accepted, and flags given on the command line winning over the file.
#include "app/cli/recipe.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "renderer/core/result.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct TempFile {
  fs::path path;
  explicit TempFile(const std::string& text) {
    static int n = 0;
    path = fs::temp_directory_path() /
           ("diffenv-recipe-" + std::to_string(::getpid()) + "-" + std::to_string(n++) + ".json");
    std::ofstream(path) << text;
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

ShotRecipe sample() {
  ShotRecipe r;
  r.settings.model = "figure5";
  r.settings.env = "courtyard";
  r.settings.shading.roughnessMode = RoughnessMode::Checker;
  r.settings.shading.checkerA = 0.1f;
  r.settings.shading.checkerB = 0.55f;
  r.settings.shading.method = DE_METHOD_STRATIFIED;
  r.settings.shading.samples = 32;
  r.settings.shading.seed = 7;
  r.settings.display.exposureEv = -0.5f;
  r.settings.display.tonemap = DE_TONEMAP_REINHARD;
  OrbitCamera c;
  c.yawDeg = 47.25;
  c.pitchDeg = -12.5;
  c.distance = 2.75;
  c.target = glm::dvec3(0.1, -0.2, 0.3);
  c.radius = 1.5;
  c.fovYDeg = 35.0;
  r.camera = c;
  r.width = 320;
  r.height = 200;
  r.frames = 24;
  r.image = "shot.png";
  r.device = "llvmpipe";
  return r;
}

TEST(Recipe, RoundTripsEveryField) {
  const ShotRecipe r = sample();
  TempFile f(recipeToJson(r).dump(2));
  ShotRecipe back = loadRecipe(f.path.string());
  EXPECT_EQ(back.settings.model, "figure5");
  EXPECT_EQ(back.settings.env, "courtyard");
  EXPECT_EQ(back.settings.shading, r.settings.shading);
  EXPECT_EQ(back.settings.display, r.settings.display);
  ASSERT_TRUE(back.camera);
  EXPECT_EQ(back.camera->yawDeg, 47.25);
  EXPECT_EQ(back.camera->pitchDeg, -12.5);
  EXPECT_EQ(back.camera->target, r.camera->target);
  EXPECT_EQ(back.camera->fovYDeg, 35.0);
  EXPECT_EQ(back.width, 320u);
  EXPECT_EQ(back.height, 200u);
  EXPECT_EQ(back.frames, 24u);
  const json j = recipeToJson(r);
  EXPECT_EQ(j.at("diffenv"), diffenvVersion());
  EXPECT_EQ(j.at("samplesPerPixel"), 24 * 32);
}

TEST(Recipe, ReadsTheViewersSettingsFile) {
  ViewerSettings s;
  s.model = "sphere";
  s.shading.roughnessMode = RoughnessMode::Uniform;
  s.shading.uniformRoughness = 0.3f;
  s.windowWidth = 640;
  s.windowHeight = 480;
  TempFile f(settingsToJson(s).dump());
  ShotRecipe r = loadRecipe(f.path.string());
  EXPECT_EQ(r.settings.shading.uniformRoughness, 0.3f);
  EXPECT_FALSE(r.camera);
  SceneOptions o;
  uint32_t frames = 1;
  std::optional<OrbitCamera> cam;
  applyRecipe(r, {}, o, frames, cam);
  EXPECT_EQ(o.values.windowWidth, 640);  // a settings file: its window size
  EXPECT_EQ(o.values.windowHeight, 480);
  EXPECT_EQ(o.values.shading.roughnessMode, RoughnessMode::Uniform);
  EXPECT_EQ(o.values.shading.uniformRoughness, 0.3f);
  EXPECT_FALSE(cam);
}

void expectError(const std::string& text, const std::string& want) {
  TempFile f(text);
  try {
    loadRecipe(f.path.string());
    ADD_FAILURE() << "accepted: " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(e.message, f.path.string() + ": " + want) << text;
    EXPECT_EQ(e.message.find('\n'), std::string::npos);
  }
}

TEST(Recipe, UnknownAndBadFieldsAreNamed) {
  json j = recipeToJson(sample());
  json k = j;
  k["colour"] = 1;
  expectError(k.dump(), "colour: unknown field");
  k = j;
  k["settings"]["roughnes"] = 0.2;
  expectError(k.dump(), "settings.roughnes: unknown field");
  k = j;
  k["settings"]["method"] = "fastest";
  expectError(k.dump(), "settings.method: 'fastest' is not one of paper, stratified, filtered, prefiltered");
  k = j;
  k["settings"]["samples"] = true;  // no number from a boolean
  expectError(k.dump(), "settings.samples: must be a whole number in 1 .. 65536");
  k = j;
  k["camera"]["pitchDeg"] = 120;
  expectError(k.dump(), "camera.pitchDeg: must be in -90 .. 90");
  k = j;
  k["camera"].erase("target");
  expectError(k.dump(), "camera.target: missing");
  k = j;
  k["width"] = "wide";
  expectError(k.dump(), "width: must be a whole number");
  k = j;
  k["accumulatedFrames"] = 0;
  expectError(k.dump(), "accumulatedFrames: must be in 1 .. 10000000");
  expectError("{\"model\": \"sphere\", \"extra\": true}", "extra: unknown field");
  TempFile notJson("{not json");
  EXPECT_THROW(loadRecipe(notJson.path.string()), InputError);
  EXPECT_THROW(loadRecipe("/definitely/not/here.json"), InputError);
}

TEST(Recipe, FlagsGivenOverrideTheFile) {
  const ShotRecipe r = sample();
  SceneOptions o;
  o.values.shading.uniformRoughness = 0.7f;  // the user's --roughness
  o.values.shading.samples = 4;              // the user's --samples
  uint32_t frames = 3;                       // the user's --frames
  std::optional<OrbitCamera> cam;
  applyRecipe(r, {"--roughness", "--samples", "--frames"}, o, frames, cam);
  EXPECT_EQ(o.values.shading.roughnessMode, RoughnessMode::Uniform);  // --roughness selects the uniform source
  EXPECT_EQ(o.values.shading.uniformRoughness, 0.7f);
  EXPECT_EQ(o.values.shading.samples, 4u);
  EXPECT_EQ(frames, 3u);
  EXPECT_EQ(o.values.shading.method, uint32_t(DE_METHOD_STRATIFIED));  // not given: the file's
  EXPECT_EQ(o.values.display.tonemap, uint32_t(DE_TONEMAP_REINHARD));
  EXPECT_EQ(o.values.windowWidth, 320);  // the recipe's image size
  EXPECT_EQ(o.values.windowHeight, 200);
  ASSERT_TRUE(cam);
  EXPECT_EQ(cam->yawDeg, 47.25);

  SceneOptions p;
  frames = 1;
  cam.reset();
  applyRecipe(r, {"--camera"}, p, frames, cam);
  EXPECT_FALSE(cam);  // --camera given: the flag's camera, not the file's
  EXPECT_EQ(frames, 24u);
  EXPECT_EQ(p.values.shading.roughnessMode, RoughnessMode::Checker);
  EXPECT_EQ(p.values.shading.checkerA, 0.1f);  // floats exactly
  EXPECT_EQ(p.values.shading.checkerB, 0.55f);
}

// A screenshot of the split view renders with its split (both estimators), unless --method picks one.
TEST(Recipe, SplitViewRendersSplit) {
  ShotRecipe r = sample();
  SceneOptions o;
  uint32_t frames = 1;
  std::optional<OrbitCamera> cam;
  applyRecipe(r, {}, o, frames, cam);
  EXPECT_FALSE(o.split);
  r.settings.views.splitView = true;
  r.settings.views.splitMethod = DE_METHOD_PREFILTERED;
  r.settings.views.splitPosition = 0.3f;
  TempFile f(recipeToJson(r).dump(2));  // through the file, as render --settings reads it
  const ShotRecipe back = loadRecipe(f.path.string());
  applyRecipe(back, {}, o, frames, cam);
  ASSERT_TRUE(o.split);
  EXPECT_EQ(o.split->first, uint32_t(DE_METHOD_PREFILTERED));
  EXPECT_EQ(o.split->second, 0.3f);
  applyRecipe(back, {"--method"}, o, frames, cam);
  EXPECT_FALSE(o.split);
}

TEST(Recipe, PathBesideTheImage) {
  EXPECT_EQ(recipePathFor("dir/diffenv-20261218-101010-1.png"), "dir/diffenv-20261218-101010-1.json");
  EXPECT_EQ(recipePathFor("shot.exr"), "shot.json");
}

}  // namespace
}  // namespace diffenv
