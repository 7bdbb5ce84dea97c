// settings_table_test.cpp — every row of the table of settings: round trip file -> struct -> file, the same
// one-line error for a bad value from every reader (settings file, recipe, flag), a flag and the file agree;
// a row of a test-only table shows up in the flags, the file and what --print-settings prints.
#include "app/cli/settings_table.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli/recipe.h"
#include "renderer/core/result.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct TempFile {
  std::string path;
  explicit TempFile(const json& j) {
    static int n = 0;
    path = (fs::temp_directory_path() /
            ("diffenv-table-" + std::to_string(::getpid()) + "-" + std::to_string(n++) + ".json"))
               .string();
    std::ofstream(path) << j.dump(2);
  }
  ~TempFile() {
    std::error_code ec;
    fs::remove(path, ec);
  }
};

// A value the row takes that differs from its default (every kind has one among these).
json sampleValue(const Setting& row) {
  std::vector<json> candidates{0.3, 0.7, 0.0625, 3, 12, 70, 100, 500, -45.5, true, false, "somewhere/model.glb"};
  candidates.push_back(json::parse(R"({"/m.glb": {"3": {"yawDeg": 10, "pitchDeg": -5, "distance": 2.5,
      "target": [0, 1, 0], "radius": 1.5, "fovYDeg": 40}}})"));  // a map of bookmarks
  for (const char* name : settingNames(row)) candidates.insert(candidates.begin(), name);
  const ViewerSettings defaults;
  for (const json& c : candidates) {
    ViewerSettings s;
    if (row.read(c, s).empty() && row.write(s) != row.write(defaults)) return c;
  }
  ADD_FAILURE() << row.key << ": no sample value";
  return nullptr;
}

// Values the row refuses: one of another type, one out of every range.
std::vector<json> badValues(const Setting& row) {
  std::vector<json> out;
  for (const json& c : {json("not a number"), json(7), json(true), json(-1e9), json(1e9), json(2.5), json(nullptr)}) {
    ViewerSettings s;
    if (!row.read(c, s).empty()) out.push_back(c);
  }
  return out;
}

std::string flagText(const json& v) { return v.is_string() ? v.get<std::string>() : v.dump(); }

// Parses `args` with the flags of `command` from `table`; returns CLI11's message on failure, "" on success.
std::string parseFlags(std::vector<std::string> args, ViewerSettings& values, unsigned command,
                       std::span<const Setting> table = settingTable()) {
  CLI::App app;
  addSettingFlags(app, values, command, "Scene", table);
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) { return e.what(); }
  return "";
}

unsigned anyCommandOf(const Setting& row) {
  for (unsigned c : {kRender, kViewer, kBench, kCompare, kReference})
    if (row.commands & c) return c;
  return 0;
}

TEST(SettingTable, KeysAndFlagsAreUniqueAndEveryRowSaysWhatItIs) {
  std::set<std::string> keys, flags;
  for (const Setting& row : settingTable()) {
    EXPECT_TRUE(row.key || row.flag);
    ASSERT_TRUE(row.value);
    if (row.key) { EXPECT_TRUE(keys.insert(row.key).second) << row.key; }
    if (row.flag) {
      EXPECT_TRUE(flags.insert(row.flag).second) << row.flag;
      EXPECT_TRUE(row.help && *row.help) << row.flag;
      EXPECT_NE(row.commands, 0u) << row.flag;
    }
    if (row.widget.kind != SettingWidget::None) { EXPECT_TRUE(row.widget.label) << row.key; }
    if (row.timeline.key) { EXPECT_TRUE(row.key) << row.timeline.key; }
  }
  EXPECT_TRUE(keys.count("envRotation") && flags.count("--env-rotation"));
  // The defaults are valid values.
  ViewerSettings s;
  EXPECT_TRUE(readSettings(writeSettings(ViewerSettings{}), s).empty());
}

TEST(SettingTable, EveryRowRoundTripsFileStructFile) {
  for (const Setting& row : settingTable()) {
    if (!row.key) continue;
    SCOPED_TRACE(row.key);
    json j = writeSettings(ViewerSettings{});
    j[row.key] = sampleValue(row);
    TempFile f(j);
    std::string warning;
    std::optional<ViewerSettings> s = loadSettingsFile(f.path, &warning);
    ASSERT_TRUE(s);
    EXPECT_EQ(warning, "");
    const json back = writeSettings(*s);
    EXPECT_EQ(back.at(row.key), row.write(*s));
    ViewerSettings direct;
    ASSERT_EQ(row.read(j[row.key], direct), "");
    EXPECT_EQ(back.at(row.key), row.write(direct));
    EXPECT_NE(back.at(row.key), row.write(ViewerSettings{}));     // the value arrived, not the default
    EXPECT_EQ(writeSettings(loadRecipe(f.path).settings), back);  // the recipe reader: the same
  }
}

TEST(SettingTable, ABadValueReadsTheSameFromEveryReader) {
  int checked = 0;
  for (const Setting& row : settingTable()) {
    if (!row.key) continue;
    for (const json& bad : badValues(row)) {
      SCOPED_TRACE(std::string(row.key) + " = " + bad.dump());
      ViewerSettings s;
      const std::string what = row.read(bad, s);
      ASSERT_NE(what, "");
      EXPECT_EQ(what.find('\n'), std::string::npos);
      // The viewer's settings file: skipped, one line.
      json j = json::object();
      j[row.key] = bad;
      TempFile file(j);
      std::string warning;
      ASSERT_TRUE(loadSettingsFile(file.path, &warning));
      EXPECT_EQ(warning, file.path + ": " + row.key + ": " + what + " (ignoring it)");
      // render --settings of that file, and of a recipe: refused.
      try {
        loadRecipe(file.path);
        ADD_FAILURE() << "accepted";
      } catch (const InputError& e) { EXPECT_EQ(e.message, file.path + ": " + row.key + ": " + what); }
      TempFile recipe(json{{"settings", j}});
      try {
        loadRecipe(recipe.path);
        ADD_FAILURE() << "accepted";
      } catch (const InputError& e) { EXPECT_EQ(e.message, recipe.path + ": settings." + row.key + ": " + what); }
      // Its flag, where the same text is a bad flag value: the flag's reader is the file's.
      const std::string flagWhat = row.readFlagText(flagText(bad), s);
      if (row.flag && row.flag[0] == '-' && !row.isSwitch() && !flagWhat.empty()) {
        ViewerSettings values;
        EXPECT_EQ(parseFlags({row.flag, flagText(bad)}, values, anyCommandOf(row)),
                  std::string(row.flag) + ": " + flagWhat);
        if (bad.is_string()) { EXPECT_EQ(flagWhat, what); }
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

TEST(SettingTable, AFlagAndTheFileAgree) {
  for (const Setting& row : settingTable()) {
    if (!row.key || !row.flag || !row.commands) continue;
    SCOPED_TRACE(row.flag);
    ViewerSettings fromFlag, fromFile;
    if (row.isSwitch()) {
      ASSERT_EQ(parseFlags({row.flag}, fromFlag, anyCommandOf(row)), "");
      ASSERT_EQ(row.read(json(row.switchSets()), fromFile), "");
    } else {
      const json v = sampleValue(row);
      std::vector<std::string> args{row.flag, flagText(v)};
      if (row.flag[0] != '-') args.erase(args.begin());  // SCENE: positional
      ASSERT_EQ(parseFlags(args, fromFlag, anyCommandOf(row)), "");
      ASSERT_EQ(row.read(v, fromFile), "");
    }
    EXPECT_EQ(row.write(fromFlag), row.write(fromFile));
  }
  // The pairs: --checker A,B is checkerA and checkerB, and selects the checker.
  ViewerSettings f;
  ASSERT_EQ(parseFlags({"--checker", "0.2,0.7"}, f, kRender), "");
  EXPECT_EQ(writeSettings(f).at("checkerA"), 0.2);
  EXPECT_EQ(writeSettings(f).at("checkerB"), 0.7);
  EXPECT_EQ(writeSettings(f).at("roughnessSource"), "checker");
  ASSERT_EQ(parseFlags({"--size", "320X200"}, f, kViewer), "");
  EXPECT_EQ(f.windowWidth, 320);
  EXPECT_EQ(f.windowHeight, 200);
  // Names in any case, and the tone curve's alias.
  ASSERT_EQ(parseFlags({"--method", "Stratified", "--tonemap", "NONE"}, f, kRender), "");
  EXPECT_EQ(f.shading.method, uint32_t(DE_METHOD_STRATIFIED));
  EXPECT_EQ(f.display.tonemap, uint32_t(DE_TONEMAP_CLAMP));
}

TEST(SettingTable, EachCommandTakesItsFlagsOnly) {
  for (unsigned command : {kRender, kReference, kBench, kViewer, kCompare}) {
    CLI::App app;
    ViewerSettings values;
    addSettingFlags(app, values, command, "Scene");
    for (const Setting& row : settingTable()) {
      if (!row.flag || std::string(row.flag) == "scene") continue;
      EXPECT_EQ(app.get_option_no_throw(row.flag) != nullptr, (row.commands & command) != 0) << row.flag;
    }
  }
}

TEST(SettingTable, ARowOfATestTableShowsUpInTheFlagsTheFileAndPrintSettings) {
  const std::vector<Setting> table{
      {.key = "testSamples",
       .flag = "--test-samples",
       .flagArg = "N",
       .help = "a test-only setting",
       .commands = kRender | kViewer,
       .value = whole(DIFFENV_FIELD(shading.samples), 1, 99)},
      {.key = "testGlow",
       .flag = "--no-test-glow",
       .help = "a test-only switch",
       .commands = kViewer,
       .value = boolean(DIFFENV_FIELD(views.coneView), false)},
  };
  // The command line: in --help, parsed, checked.
  CLI::App app;
  ViewerSettings values;
  values.views.coneView = true;
  addSettingFlags(app, values, kViewer, "Scene", table);
  EXPECT_NE(app.help().find("--test-samples"), std::string::npos);
  EXPECT_NE(app.help().find("a test-only switch"), std::string::npos);
  std::vector<std::string> args{"--no-test-glow", "7", "--test-samples"};  // reversed
  app.parse(args);
  EXPECT_EQ(values.shading.samples, 7u);
  EXPECT_FALSE(values.views.coneView);
  ViewerSettings bad;
  EXPECT_EQ(parseFlags({"--test-samples", "100"}, bad, kRender, table),
            "--test-samples: must be a whole number in 1 .. 99");
  // The file (what --print-settings prints is this writer's output): written, read back, checked.
  const json j = writeSettings(values, table);
  EXPECT_EQ(j, json({{"testSamples", 7}, {"testGlow", false}}));
  ViewerSettings back;
  EXPECT_TRUE(readSettings(j, back, table).empty());
  EXPECT_EQ(back.shading.samples, 7u);
  const std::vector<SettingProblem> p = readSettings(json{{"testSamples", 0}}, back, table);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].field, "testSamples");
  EXPECT_EQ(p[0].what, "must be a whole number in 1 .. 99");
  // The flags over a saved file.
  ViewerSettings saved;
  applyGivenFlags(values, {"--test-samples"}, saved, table);
  EXPECT_EQ(saved.shading.samples, 7u);
  EXPECT_TRUE(saved.views.coneView == ViewerSettings{}.views.coneView);
}

// The kinds the next settings need beyond those above: a value that may be unset (--camera-index N), and any
// JSON shape (bookmarks per model: a map). Test-only fields stand in for the members those settings will have.
std::optional<int>& testIndex(ViewerSettings&) {
  static std::optional<int> v;
  return v;
}
using Marks = std::map<std::string, std::vector<double>>;
Marks& testMarks() {
  static Marks m;
  return m;
}
std::string readMarks(const json& v, ViewerSettings&) {
  const std::string why = "must be an object of model -> [number, ...]";
  if (!v.is_object()) return why;
  Marks m;
  for (auto it = v.begin(); it != v.end(); ++it) {
    if (!it.value().is_array()) return why;
    for (const json& x : it.value())
      if (!x.is_number()) return why;
    m[it.key()] = it.value().get<std::vector<double>>();
  }
  testMarks() = m;
  return "";
}

TEST(SettingTable, OptionalValuesAndMapsAreRowsToo) {
  const std::vector<Setting> table{
      {.key = "testCameraIndex",
       .flag = "--test-camera-index",
       .flagArg = "N",
       .help = "a test-only optional setting",
       .commands = kRender,
       .value = optionalWhole(testIndex, 0, 9)},
      {.key = "testBookmarks",
       .value = custom({[](const ViewerSettings&) { return json(testMarks()); }, readMarks,
                        [](const ViewerSettings&, ViewerSettings&) {}, "an object of model -> [number, ...]"})},
  };
  ViewerSettings s;
  testIndex(s).reset();
  testMarks().clear();
  EXPECT_EQ(writeSettings(s, table), json::parse(R"({"testCameraIndex": null, "testBookmarks": {}})"));
  EXPECT_TRUE(
      readSettings(json::parse(R"({"testCameraIndex": 3, "testBookmarks": {"a.glb": [1, 2.5]}})"), s, table).empty());
  EXPECT_EQ(testIndex(s), 3);
  EXPECT_EQ(writeSettings(s, table), json::parse(R"({"testCameraIndex": 3, "testBookmarks": {"a.glb": [1, 2.5]}})"));
  const std::vector<SettingProblem> p =
      readSettings(json::parse(R"({"testCameraIndex": 10, "testBookmarks": [1]})"), s, table);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].what, "must be a whole number in 0 .. 9, or null (none)");
  EXPECT_EQ(p[1].what, "must be an object of model -> [number, ...]");
  EXPECT_EQ(testIndex(s), 3);  // kept
  EXPECT_EQ(testMarks().size(), 1u);
  EXPECT_TRUE(readSettings(json::parse(R"({"testCameraIndex": null})"), s, table).empty());
  EXPECT_FALSE(testIndex(s));
  ViewerSettings values;
  EXPECT_EQ(parseFlags({"--test-camera-index", "7"}, values, kRender, table), "");
  EXPECT_EQ(testIndex(values), 7);
  EXPECT_EQ(parseFlags({"--test-camera-index", "none"}, values, kRender, table), "");
  EXPECT_FALSE(testIndex(values));
  EXPECT_EQ(parseFlags({"--test-camera-index", "x"}, values, kRender, table),
            "--test-camera-index: must be a whole number in 0 .. 9, or null (none)");
}

TEST(SettingTable, NumbersAreWrittenShortAndReadExactly) {
  EXPECT_EQ(shortestFloat(0.6f), 0.6);
  EXPECT_EQ(float(shortestFloat(0.1f)), 0.1f);
  EXPECT_EQ(numberText(1e6), "1e6");
  EXPECT_EQ(numberText(1e-30), "1e-30");
  EXPECT_EQ(numberText(-40.0), "-40");
  EXPECT_EQ(numberText(0.05), "0.05");
}

}  // namespace
}  // namespace diffenv

namespace diffenv {
namespace {

TEST(SettingTable, BookmarksAreCheckedCamerasPerModel) {
  const Setting& row = setting("bookmarks");
  ViewerSettings s;
  const json good = json::parse(R"({"/a.glb": {"1": {"yawDeg": 10, "pitchDeg": -5, "distance": 2.5,
      "target": [0, 1, 0], "radius": 1.5, "fovYDeg": 40}}, "sphere": {}})");
  ASSERT_EQ(row.read(good, s), "");
  ASSERT_EQ(s.bookmarks.size(), 1u);  // an empty model holds nothing
  const OrbitCamera& c = s.bookmarks.at("/a.glb").at(1);
  EXPECT_EQ(c.yawDeg, 10.0);
  EXPECT_EQ(c.target.y, 1.0);
  EXPECT_EQ(c.radius, 1.5);
  EXPECT_EQ(row.write(s), json::parse(R"({"/a.glb": {"1": {"yawDeg": 10.0, "pitchDeg": -5.0, "distance": 2.5,
      "target": [0.0, 1.0, 0.0], "radius": 1.5, "fovYDeg": 40.0}}})"));
  json bad = good;
  bad["/a.glb"]["1"]["pitchDeg"] = 95;
  EXPECT_EQ(row.read(bad, s), "/a.glb: 1: pitchDeg: must be a number in -90 .. 90");
  bad = good;
  bad["/a.glb"]["10"] = bad["/a.glb"]["1"];
  EXPECT_EQ(row.read(bad, s), "must be an object of model -> {\"1\" .. \"9\": camera}");
  bad = good;
  bad["/a.glb"]["1"].erase("target");
  EXPECT_EQ(row.read(bad, s), "/a.glb: 1: target: missing");
  bad = good;
  bad["/a.glb"]["1"]["lens"] = 1;
  EXPECT_EQ(row.read(bad, s), "/a.glb: 1: lens: unknown field");
  EXPECT_EQ(s.bookmarks.at("/a.glb").at(1).yawDeg, 10.0);  // a bad value keeps what was there
  // A recipe leaves them out: they are the viewer's, not what made the image.
  ShotRecipe r;
  r.settings = s;
  EXPECT_FALSE(recipeToJson(r).at("settings").contains("bookmarks"));
  EXPECT_TRUE(recipeToJson(r).at("settings").contains("cameraIndex"));
}

}  // namespace
}  // namespace diffenv
