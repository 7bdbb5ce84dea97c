// watch_test.cpp — the file watch: a touch, a write and a replacement by rename are changes; a change is reported
// once it holds still, once; a running load defers it; a vanished file is a change too.
#include "app/viewer/watch.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "renderer/core/test_files.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;

// Writes `text` to `name` in the folder and returns its path (what a test watches).
std::string write(const TempDir& t, const std::string& name, const std::string& text) {
  writeBytes(t.file(name), text);
  return t.file(name);
}

// A temporary folder and a watch on one file written there first.
class WatchedFile : public ::testing::Test {
 protected:
  std::string watchNew(const std::string& name, const std::string& text) {
    const std::string path = write(t, name, text);
    setWatchedFiles(w, {path});
    return path;
  }
  TempDir t{"diffenv-watch-test"};
  FileWatch w;
};

TEST(FileWatch, ReportsAChangeOnceItHoldsStill) {
  TempDir t("diffenv-watch-test");
  const std::string a = write(t, "a.gltf", "{}"), b = write(t, "a.bin", "1234");
  FileWatch w;
  setWatchedFiles(w, {a, b, a});
  ASSERT_EQ(w.files.size(), 2u);  // duplicates once
  EXPECT_TRUE(pollFileWatch(w, 1.0, true).changed.empty());
  write(t, "a.bin", "12345");
  WatchEvent e = pollFileWatch(w, 1.01, true);  // polled less than kWatchPollS ago: not even looked at
  EXPECT_FALSE(e.waiting);
  e = pollFileWatch(w, 1.1, true);  // seen, not settled
  EXPECT_TRUE(e.changed.empty());
  EXPECT_TRUE(e.waiting);
  e = pollFileWatch(w, 1.1 + kWatchSettleS + 0.01, true);
  ASSERT_EQ(e.changed.size(), 1u);
  EXPECT_EQ(e.changed[0], b);
  EXPECT_EQ(e.changedAtNs, stampOf(b).mtimeNs);
  EXPECT_TRUE(pollFileWatch(w, 3.0, true).changed.empty());  // once
}

TEST_F(WatchedFile, AFileStillBeingWrittenWaits) {
  const std::string a = watchNew("a.glb", "x");
  write(t, "a.glb", "xy");
  EXPECT_TRUE(pollFileWatch(w, 1.0, true).waiting);
  write(t, "a.glb", "xyz");  // it grew again: the clock starts over
  EXPECT_TRUE(pollFileWatch(w, 1.1, true).changed.empty());
  EXPECT_TRUE(pollFileWatch(w, 1.2, true).changed.empty());
  EXPECT_EQ(pollFileWatch(w, 1.1 + kWatchSettleS + 0.01, true).changed.size(), 1u);
}

TEST_F(WatchedFile, FollowsAReplacementByRenameAndAVanishedFile) {
  const std::string a = watchNew("env.hdr", "same bytes");
  const FileStamp before = stampOf(a);
  const std::string tmp = write(t, "env.hdr.tmp", "same bytes");  // same size, maybe the same mtime: a new inode
  fs::last_write_time(tmp, fs::last_write_time(a));
  fs::rename(tmp, a);
  EXPECT_NE(stampOf(a).inode, before.inode);
  EXPECT_TRUE(pollFileWatch(w, 1.0, true).waiting);
  EXPECT_EQ(pollFileWatch(w, 2.0, true).changed.size(), 1u);
  fs::remove(a);
  EXPECT_TRUE(pollFileWatch(w, 3.0, true).waiting);
  const WatchEvent gone = pollFileWatch(w, 4.0, true);
  ASSERT_EQ(gone.changed.size(), 1u);
  EXPECT_EQ(gone.changedAtNs, 0);
  write(t, "env.hdr", "back");
  pollFileWatch(w, 5.0, true);
  EXPECT_EQ(pollFileWatch(w, 6.0, true).changed.size(), 1u);
}

TEST_F(WatchedFile, ARunningLoadDefersTheReportAndNewPathsStartUnchanged) {
  const std::string a = watchNew("a.gltf", "{}");
  write(t, "a.gltf", "{ }");
  pollFileWatch(w, 1.0, false);
  WatchEvent e = pollFileWatch(w, 2.0, false);
  EXPECT_TRUE(e.changed.empty());
  EXPECT_TRUE(e.waiting);
  const std::string tex = write(t, "tex.png", "png");
  setWatchedFiles(w, {a, tex});  // a reload read a new texture: a keeps its pending change
  e = pollFileWatch(w, 3.0, true);
  ASSERT_EQ(e.changed.size(), 1u);
  EXPECT_EQ(e.changed[0], a);
  EXPECT_FALSE(stampOf(t.file("missing")).exists);
}

}  // namespace
}  // namespace diffenv
