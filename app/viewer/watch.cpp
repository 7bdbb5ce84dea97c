// watch.cpp — polling stat(2) of the files shown, settling changes, and the viewer's reload of what changed.
#include "app/viewer/watch.h"

#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/viewer/session.h"
#include "app/viewer/ui.h"
#include "renderer/core/strings.h"

namespace diffenv {

namespace fs = std::filesystem;

FileStamp stampOf(const std::string& path) {
  struct stat st {};
  FileStamp s;
  if (::stat(path.c_str(), &st) != 0) return s;
  s.exists = true;
  s.mtimeNs = int64_t(st.st_mtim.tv_sec) * 1000000000ll + st.st_mtim.tv_nsec;
  s.size = uint64_t(st.st_size);
  s.inode = uint64_t(st.st_ino);
  s.device = uint64_t(st.st_dev);
  return s;
}

int64_t realtimeNs() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return int64_t(t.tv_sec) * 1000000000ll + t.tv_nsec;
}

void setWatchedFiles(FileWatch& w, const std::vector<std::string>& paths) {
  std::vector<FileWatch::Entry> next;
  for (const std::string& p : paths) {
    if (std::any_of(next.begin(), next.end(), [&](const FileWatch::Entry& e) { return e.path == p; })) continue;
    auto old = std::find_if(w.files.begin(), w.files.end(), [&](const FileWatch::Entry& e) { return e.path == p; });
    if (old != w.files.end()) next.push_back(*old);
    else next.push_back({.path = p, .seen = stampOf(p)});
  }
  w.files = std::move(next);
}

WatchEvent pollFileWatch(FileWatch& w, double now, bool canReport, double interval, double settle) {
  WatchEvent ev;
  if (w.files.empty()) return ev;
  if (now < w.nextPoll) {
    ev.waiting = std::any_of(w.files.begin(), w.files.end(), [](const FileWatch::Entry& e) { return e.waiting; });
    return ev;
  }
  w.nextPoll = now + interval;
  for (FileWatch::Entry& e : w.files) {
    const FileStamp now_ = stampOf(e.path);
    if (now_ == e.seen) {  // changed back (or never changed)
      e.waiting = false;
      continue;
    }
    if (!e.waiting || !(now_ == e.pending)) {  // a new change: start waiting for it to hold still
      e.pending = now_;
      e.pendingSince = now;
      e.waiting = true;
    }
    ev.waiting = true;
  }
  // A change is reported when every changed file has held still (an exporter writes the .bin, then the .gltf).
  bool settled = ev.waiting;
  for (const FileWatch::Entry& e : w.files) settled = settled && (!e.waiting || now - e.pendingSince >= settle);
  if (!settled || !canReport) return ev;
  ev.waiting = false;
  for (FileWatch::Entry& e : w.files) {
    if (!e.waiting) continue;
    ev.changed.push_back(e.path);
    if (e.pending.exists) ev.changedAtNs = std::max(ev.changedAtNs, e.pending.mtimeNs);
    e.seen = e.pending;
    e.waiting = false;
  }
  return ev;
}

WatchWaker::~WatchWaker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void WatchWaker::watch(const std::vector<std::string>& paths) {
  {
    std::lock_guard lock(mutex_);
    paths_ = paths;
    ++generation_;
  }
  if (!thread_.started()) thread_.start([this] { run(); });
}

void WatchWaker::run() {
  std::vector<std::string> paths;
  std::vector<FileStamp> last;
  uint64_t seen = ~0ull;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, std::chrono::duration<double>(kWatchPollS), [this] { return stop_; });
      if (stop_) return;
      if (seen != generation_) {  // a new set: its stamps now, no wake-up for them
        seen = generation_;
        paths = paths_;
        last.clear();
        for (const std::string& p : paths) last.push_back(stampOf(p));
        continue;
      }
    }
    bool changed = false;
    for (size_t i = 0; i < paths.size(); ++i) {
      const FileStamp now = stampOf(paths[i]);
      if (!(now == last[i])) last[i] = now, changed = true;
    }
    if (changed) glfwPostEmptyEvent();  // thread-safe; the loop then polls the watch
  }
}

namespace {

bool isModelFile(const std::string& path) {
  const std::string e = lowerExtension(path);
  return e == ".gltf" || e == ".glb";
}

// The model's files: the path in the settings (a symlink swapped is a change too) and what the loader read.
std::vector<std::string> modelFiles(const ViewerSession& s) {
  std::vector<std::string> out;
  if (!isModelFile(s.settings.model)) return out;  // the sphere, a named scene
  out.push_back(s.settings.model);
  if (s.views.scene) out.insert(out.end(), s.views.scene->sourceFiles.begin(), s.views.scene->sourceFiles.end());
  return out;
}

std::vector<std::string> envFiles(const ViewerSession& s) {
  const std::string& e = s.settings.env;
  if (e.empty() || e == "builtin") return {};
  std::error_code ec;
  if (fs::exists(e, ec)) return {e};
  std::string installed = findInstalledEnvironment(e);
  return installed.empty() ? std::vector<std::string>{} : std::vector<std::string>{installed};
}

std::string names(const std::vector<std::string>& paths) {
  std::string out = fs::path(paths.front()).filename().string();
  if (paths.size() > 1) out += " and " + std::to_string(paths.size() - 1) + " more";
  return out;
}

// A reload asked for has finished: a new scene (or environment) means it is on screen from the next frame.
void reportReload(FileFollow& f, bool& asked, uint64_t askedGen, uint64_t gen, int64_t changedNs, int64_t askedNs,
                  const char* what, const std::string& name) {
  asked = false;
  if (gen == askedGen) return;  // it failed: finishLoads showed the error and kept the previous one
  const int64_t now = realtimeNs();
  const double latency = changedNs > 0 ? double(now - changedNs) * 1e-9 : -1.0;
  char line[256];
  if (latency >= 0.0)
    std::snprintf(line, sizeof line,
                  "reloaded %s %s (%.2f s after it changed on disk: settled after %.2f s, loaded in %.2f s)", what,
                  name.c_str(), latency, double(askedNs - changedNs) * 1e-9, double(now - askedNs) * 1e-9);
  else std::snprintf(line, sizeof line, "reloaded %s %s", what, name.c_str());
  f.message = line;
  std::fprintf(stderr, "diffenv: %s\n", line);
}

}  // namespace

void followFiles(ViewerSession& s, double now) {
  FileFollow& f = s.files;
  if (!s.settings.watchFiles || s.driver || s.bench) {
    if (!f.model.files.empty() || !f.env.files.empty()) f = FileFollow{};  // watching again starts afresh
    return;
  }
  if (f.modelAsked && !busy(s.loaders, true))
    reportReload(f, f.modelAsked, f.askedSceneGen, s.views.sceneGen, f.modelChangedNs, f.modelAskedNs, "model",
                 s.status.modelName);
  if (f.envAsked && !busy(s.loaders, false))
    reportReload(f, f.envAsked, f.askedEnvGen, s.views.envGen, f.envChangedNs, f.envAskedNs, "environment",
                 s.status.envName);
  // The sets follow what is shown: a new model or environment, or a reload that read other files.
  const bool modelSet = f.sceneGen != s.views.sceneGen || f.modelName != s.settings.model;
  const bool envSet = f.envGen != s.views.envGen || f.envName != s.settings.env;
  if (modelSet) {
    setWatchedFiles(f.model, modelFiles(s));
    f.sceneGen = s.views.sceneGen;
    f.modelName = s.settings.model;
  }
  if (envSet) {
    setWatchedFiles(f.env, envFiles(s));
    f.envGen = s.views.envGen;
    f.envName = s.settings.env;
  }
  if (modelSet || envSet) {
    std::vector<std::string> all;
    for (const FileWatch* w : {&f.model, &f.env})
      for (const FileWatch::Entry& e : w->files) all.push_back(e.path);
    if (!f.waker) f.waker = std::make_unique<WatchWaker>();
    f.waker->watch(all);
  }
  const WatchEvent m = pollFileWatch(f.model, now, !busy(s.loaders, true));
  if (!m.changed.empty()) {
    std::fprintf(stderr, "diffenv: %s changed on disk: reloading the model\n", names(m.changed).c_str());
    requestModel(s.loaders, s.settings.model);  // the same name: finishLoads keeps the camera
    f.modelAsked = true;
    f.askedSceneGen = s.views.sceneGen;
    f.modelChangedNs = m.changedAtNs;
    f.modelAskedNs = realtimeNs();
  }
  const WatchEvent e = pollFileWatch(f.env, now, !busy(s.loaders, false));
  if (!e.changed.empty()) {
    std::fprintf(stderr, "diffenv: %s changed on disk: reloading the environment\n", names(e.changed).c_str());
    requestEnvironment(s.loaders, s.settings.env);
    f.envAsked = true;
    f.askedEnvGen = s.views.envGen;
    f.envChangedNs = e.changedAtNs;
    f.envAskedNs = realtimeNs();
  }
  // The loop sleeps up to 0.25 s between events when idle: keep it awake while a change settles.
  if (m.waiting || e.waiting) glfwPostEmptyEvent();
}

void drawWatchPanel(ViewerSession& s) {
  if (s.driver || !s.settings.showPanel) return;
  ImGui::Begin("diffenv");  // appends this section to the panel
  if (ImGui::CollapsingHeader("reload", ImGuiTreeNodeFlags_DefaultOpen)) {
    settingWidget(s.settings, "watchFiles");
    const FileFollow& f = s.files;
    ImGui::TextDisabled("%s", !s.settings.watchFiles ? "off (--no-watch)"
                              : !f.message.empty()   ? f.message.c_str()
                                                     : "watching the model's and the environment's files");
  }
  ImGui::End();
}

}  // namespace diffenv
