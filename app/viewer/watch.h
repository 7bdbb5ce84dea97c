// watch.h — files that reload when they change on disk: the model (its .gltf/.glb, buffers and textures) and the
// environment, re-stat'ed by path (so a file replaced by rename, as editors and exporters save, is followed) and
// reported once a change has held still for a moment (a half-written file is not read until it stops growing).
#pragma once
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "renderer/core/parallel.h"

namespace diffenv {

// What stat(2) says of a path (following symlinks): a change of any field is a change of the file.
struct FileStamp {
  bool exists = false;
  int64_t mtimeNs = 0;  // st_mtim, ns since the epoch (CLOCK_REALTIME)
  uint64_t size = 0, inode = 0, device = 0;
  bool operator==(const FileStamp&) const = default;
};
FileStamp stampOf(const std::string& path);
// CLOCK_REALTIME in ns: what a file's mtime is measured against (the reload latency).
int64_t realtimeNs();

// A set of files, each reported once its change has held still for `settle` seconds.
struct FileWatch {
  struct Entry {
    std::string path;
    FileStamp seen;           // as last reported (or when it started being watched)
    FileStamp pending;        // the changed stamp being waited on
    double pendingSince = 0;  // when `pending` was first seen
    bool waiting = false;     // pending != seen
  };
  std::vector<Entry> files;
  double nextPoll = 0.0;
};

inline constexpr double kWatchPollS = 0.05;    // how often the files are re-stat'ed
inline constexpr double kWatchSettleS = 0.15;  // how long a change must hold still before it is reported

// Replaces the set of paths; a path already watched keeps its stamps (and a change it is waiting on).
void setWatchedFiles(FileWatch& w, const std::vector<std::string>& paths);

struct WatchEvent {
  std::vector<std::string> changed;  // settled changes (a vanished file counts: its reload says so)
  int64_t changedAtNs = 0;           // the latest mtime among them (0: a file vanished)
  bool waiting = false;              // some change is not settled yet (poll again soon)
};
// Re-stats the files at most every `interval` seconds of `now`. With `canReport` false (a load is running)
// settled changes stay waiting, to be reported by a later poll.
WatchEvent pollFileWatch(FileWatch& w, double now, bool canReport, double interval = kWatchPollS,
                         double settle = kWatchSettleS);

// Wakes the frame loop (glfwPostEmptyEvent) as soon as a watched file's stamp changes: an idle viewer sleeps up to
// 0.25 s between events, and this way it notices a change within kWatchPollS instead. A thread of its own that
// only stat(2)s the paths; the loop's pollFileWatch still decides what changed and when it has settled.
class WatchWaker {
 public:
  WatchWaker() = default;
  WatchWaker(const WatchWaker&) = delete;
  WatchWaker& operator=(const WatchWaker&) = delete;
  ~WatchWaker();
  void watch(const std::vector<std::string>& paths);  // replaces the set; starts the thread the first time

 private:
  void run();
  std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<std::string> paths_;
  uint64_t generation_ = 0;
  bool stop_ = false;
  BackgroundThread thread_;
};

// The viewer's watch of the files shown (ViewerSession::files).
struct FileFollow {
  FileWatch model, env;
  uint64_t sceneGen = ~0ull, envGen = ~0ull;  // the KernelViews generations the sets were made for
  std::string modelName, envName;             // ... and the settings' model and environment
  bool modelAsked = false, envAsked = false;  // a reload is running
  uint64_t askedSceneGen = 0, askedEnvGen = 0;
  int64_t modelChangedNs = 0, envChangedNs = 0;  // the changed files' mtime
  int64_t modelAskedNs = 0, envAskedNs = 0;      // when the reload was asked for
  std::unique_ptr<WatchWaker> waker;             // made when the first set is watched
  std::string message;                           // the last reload, for the panel
};

struct ViewerSession;

// The viewer's side (app/viewer/loop.cpp calls it once per frame, after the loads): keeps the watched sets equal
// to the files of the model and the environment shown, asks the loaders to reload what changed (the camera and
// every setting stay; a broken file's error shows in the panel and the previous scene stays), and reports each
// reload with its latency from the file's mtime. Off with --no-watch (the watchFiles setting), for the demo and
// the interaction benchmark.
void followFiles(ViewerSession& s, double now);
// Between ImGui::NewFrame and ImGui::Render: the panel's "reload" section (the watchFiles checkbox, the last reload).
void drawWatchPanel(ViewerSession& s);

}  // namespace diffenv
