// video_test.cpp — frame patterns (--turntable's -o): one placeholder, its padding, and the refusals.
#include "app/cli/video.h"

#include <gtest/gtest.h>

#include "renderer/core/result.h"

namespace diffenv {
namespace {

std::string errorOf(const std::string& pattern) {
  try {
    checkFramePattern("-o", pattern);
  } catch (const InputError& e) { return e.message; }
  return "";
}

TEST(FramePattern, ExpandsTheOnePlaceholder) {
  EXPECT_EQ(expandFramePattern("out/frame_{:04d}.png", 7), "out/frame_0007.png");
  EXPECT_EQ(expandFramePattern("f{}.exr", 123), "f123.exr");
  EXPECT_EQ(expandFramePattern("f{:3d}.png", 5), "f  5.png");
  EXPECT_EQ(expandFramePattern("f{:02d}.png", 1234), "f1234.png");  // wider numbers are not cut
  for (const char* ok : {"a/b_{:04d}.png", "{}.exr", "x{:d}.png", "x{:012d}.png"}) EXPECT_EQ(errorOf(ok), "") << ok;
}

TEST(FramePattern, RefusesWithOneLine) {
  EXPECT_NE(errorOf("frames/x.png").find("has no {} placeholder"), std::string::npos);
  EXPECT_NE(errorOf("f_{}_{:02d}.png").find("has 2 placeholders"), std::string::npos);
  EXPECT_NE(errorOf("f_{:x}.png").find("only {} or {:0Nd}"), std::string::npos);
  EXPECT_NE(errorOf("f_{:0100d}.png").find("only {} or {:0Nd}"), std::string::npos);
  EXPECT_NE(errorOf("f_}.png").find("without its '{'"), std::string::npos);
  EXPECT_NE(errorOf("f_{.png").find("only {} or {:0Nd}"), std::string::npos);
  EXPECT_NE(errorOf("d{}/f.png").find("not the folder"), std::string::npos);
  for (const char* bad : {"x.png", "f_{}_{}.png", "d{}/f.png"})
    EXPECT_EQ(errorOf(bad).find('\n'), std::string::npos) << bad;
}

}  // namespace
}  // namespace diffenv
