// screenshot_test.cpp — screenshot names: timestamped, numbered, never an existing file.
#include "app/viewer/screenshot.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

namespace diffenv {
namespace {

namespace fs = std::filesystem;

TEST(Screenshot, NamesCountUpAndNeverReplaceAFile) {
  fs::path d = fs::temp_directory_path() / ("diffenv-shot-test-" + std::to_string(::getpid()));
  fs::create_directories(d);
  std::tm tm{};
  tm.tm_year = 2024 - 1900;
  tm.tm_mon = 2;
  tm.tm_mday = 5;
  tm.tm_hour = 7;
  tm.tm_min = 8;
  tm.tm_sec = 9;
  tm.tm_isdst = -1;
  std::time_t t = std::mktime(&tm);
  Result<std::string> a = reserveScreenshotPath(d.string(), "png", t);
  ASSERT_TRUE(a) << a.error();
  EXPECT_EQ(fs::path(*a).filename(), "diffenv-20240305-070809-1.png");
  std::ofstream(*a) << "earlier screenshot";
  Result<std::string> b = reserveScreenshotPath(d.string(), "png", t);
  ASSERT_TRUE(b);
  EXPECT_EQ(fs::path(*b).filename(), "diffenv-20240305-070809-2.png");
  std::ofstream(d / "diffenv-20240305-070809-3.png") << "someone else's";
  Result<std::string> c = reserveScreenshotPath(d.string(), "png", t);
  ASSERT_TRUE(c);
  EXPECT_EQ(fs::path(*c).filename(), "diffenv-20240305-070809-4.png");
  std::ifstream in(*a);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "earlier screenshot");
  Result<std::string> exr = reserveScreenshotPath(d.string(), "exr", t);
  ASSERT_TRUE(exr);
  EXPECT_EQ(fs::path(*exr).filename(), "diffenv-20240305-070809-1.exr");
  EXPECT_FALSE(reserveScreenshotPath((d / "missing").string(), "png", t));
  fs::remove_all(d);
}

}  // namespace
}  // namespace diffenv
