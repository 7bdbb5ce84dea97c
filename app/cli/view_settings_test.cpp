// view_settings_test.cpp — the cone and error view controls persist in viewer.json; bad values are named.
#include "app/cli/view_settings.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/cli/settings.h"

namespace diffenv {
namespace {

TEST(ViewSettings, RoundTripThroughTheSettingsFile) {
  ViewerSettings s;
  s.views.coneView = true;
  s.views.splitView = true;
  s.views.splitMethod = DE_METHOD_PREFILTERED;
  s.views.splitPosition = 0.3f;
  s.views.errorView = true;
  s.views.errorOpacity = 0.4f;
  s.views.errorScale = 0.125f;
  s.views.errorReduction = 6;
  const nlohmann::json j = settingsToJson(s);
  EXPECT_EQ(j.at("errorReduction"), 6);
  EXPECT_EQ(j.at("splitMethod"), "prefiltered");
  std::string problems;
  const ViewerSettings back = settingsFromJson(j, ViewerSettings{}, &problems);
  EXPECT_EQ(problems, "");
  EXPECT_EQ(back.views, s.views);
  EXPECT_EQ(settingsFromJson(settingsToJson(ViewerSettings{}), s, nullptr).views, ViewSettings{});
}

TEST(ViewSettings, BadValuesAreNamedAndKeepTheirValue) {
  nlohmann::json j = {{"coneView", 1},        {"errorView", true},     {"errorOpacity", 1.5},
                      {"errorScale", "big"},  {"errorReduction", 2.5}, {"splitMethod", "fastest"},
                      {"splitPosition", 0.99}};
  std::string problems;
  ViewSettings v;
  viewSettingsFromJson(j, v, &problems);
  EXPECT_EQ(problems, "splitMethod, splitPosition, coneView, errorOpacity, errorScale, errorReduction");
  EXPECT_TRUE(v.errorView);
  EXPECT_FALSE(v.coneView);
  EXPECT_EQ(v.errorOpacity, ViewSettings{}.errorOpacity);
  EXPECT_EQ(v.errorReduction, ViewSettings{}.errorReduction);
  problems.clear();
  viewSettingsFromJson(nlohmann::json{{"errorReduction", 17}}, v, &problems);
  viewSettingsFromJson(nlohmann::json{{"errorReduction", 1}}, v, &problems);
  EXPECT_EQ(problems, "errorReduction, errorReduction");
}

}  // namespace
}  // namespace diffenv
