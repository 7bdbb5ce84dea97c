// player.cpp — the demo player: the timeline driving the viewer (app/viewer/driver.h).
#include "app/demo/player.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <map>
#include <optional>

#include "app/cli/scene_options.h"
#include "app/cli/settings_table.h"
#include "app/demo/layout.h"
#include "app/demo/timeline.h"
#include "renderer/core/result.h"

namespace diffenv {

namespace {

constexpr double kCursorSlack = 3.0;      // window pixels of pointer motion that still count as "not moved"
constexpr double kMaxStep = 0.5;          // seconds the demo clock advances per frame at most (slow frames)
constexpr double kPrefetchSeconds = 4.0;  // environments load on a worker this long before they are shown

class DemoPlayer final : public ViewerDriver {
 public:
  DemoPlayer(const DemoOptions& o, const std::string& userEnv) : options_(o), userEnv_(userEnv) {}

  // The demo's captions name what each segment draws: no frame budget unless --frame-target asks for one
  // (the viewer applies it after this); the panel hidden.
  void configure(ViewerSettings& s) override {
    s.budget.enabled = false;
    s.showPanel = false;
  }

  void open() override {
    timeline_ = loadTimeline(demoTimelinePath(options_));
    envs_ = knownEnvironments(userEnv_);
  }

  // Pause/resume, then (playing) the timeline's camera yaw, shading and environment at the demo's clock.
  void frame(DriverFrame& f, const DriverInput& in, double now) override {
    bool moved = in.moved;
    // A pointer that moves over the window counts too, beyond a little slack.
    if (haveCursor_ && in.hovered && std::fabs(in.cursorX - cursorX_) + std::fabs(in.cursorY - cursorY_) > kCursorSlack)
      moved = true;
    haveCursor_ = true;
    cursorX_ = in.cursorX;
    cursorY_ = in.cursorY;

    if (!paused_ && (in.space || in.otherKey || moved)) pause(f);
    else if (paused_ && in.space) resume(f);
    const double dt = lastNow_ < 0.0 ? 0.0 : std::clamp(now - lastNow_, 0.0, kMaxStep);
    lastNow_ = now;
    if (paused_) return;
    clock_ += dt;
    f.settings.showPanel = false;
    apply(f);
  }

  // The captions (playing or paused): the segment's, and what is shown.
  std::vector<OverlayText> overlay(const DriverFrame& f, int width, int height) override {
    DemoFrame shown = frame_;
    shown.shading = f.settings.shading;  // paused: what the user has set
    shown.env.name = f.envName;
    DemoCaption c = demoCaption(shown, f.fps, 1);
    if (paused_) c.title = "Paused - Space resumes the demo";
    const DemoLayout layout = demoLayout(width, height, c);
    return {overlayText(layout.stats), overlayText(layout.title)};
  }

 private:
  static OverlayText overlayText(const CaptionLine& l) {
    return OverlayText{l.text, l.x, l.y, l.pixelSize, l.padding, l.width, l.height, kCaptionBoxOpacity};
  }

  std::shared_future<Environment>& prefetch(const KnownEnv& k) {
    auto it = loading_.find(k.spec);
    if (it == loading_.end())
      it = loading_.emplace(k.spec, std::async(std::launch::async, loadEnvironmentOption, k.spec).share()).first;
    return it->second;
  }

  void skip(const KnownEnv& k, const std::string& why) {
    if (!failed_.count(k.spec))
      std::fprintf(stderr, "diffenv: warning: demo: skipping %s: %s\n", k.name.c_str(), why.c_str());
    failed_[k.spec] = why;
  }

  // The environment for `k`, waiting for its load if it is still running; nullptr if it failed.
  const Environment* environmentFor(const KnownEnv& k) {
    std::shared_future<Environment>& f = prefetch(k);
    try {
      return &f.get();
    } catch (const InputError& e) { skip(k, e.message); }
    return nullptr;
  }

  void apply(DriverFrame& f) {
    frame_ = evaluateTimeline(timeline_, envs_, userEnv_, clock_);
    if (!added_) added_ = f.settings;
    ViewerSettings base = f.settings;
    copyAddedFields(*added_, base);
    f.settings.shading = applyDemoShading(base.shading, frame_.shading);
    double yaw = std::fmod(f.home.yawDeg + frame_.yawDeg + yawOffset_, 360.0);
    f.camera.yawDeg = yaw < -180.0 ? yaw + 360.0 : yaw > 180.0 ? yaw - 360.0 : yaw;
    const KnownEnv& want = frame_.env;
    if (want.spec != shownEnv_ && !failed_.count(want.spec)) {
      if (const Environment* env = environmentFor(want)) {
        try {
          f.showEnvironment(*env, want.name);
        } catch (const InputError& e) { skip(want, e.message); }
      }
      shownEnv_ = want.spec;
    }
    const KnownEnv ahead = evaluateTimeline(timeline_, envs_, userEnv_, clock_ + kPrefetchSeconds).env;
    if (!failed_.count(ahead.spec)) prefetch(ahead);
  }

  void pause(DriverFrame& f) {
    paused_ = true;
    f.settings.showPanel = true;  // the controls are the user's now
    if (f.verbose) std::fprintf(stderr, "diffenv: demo paused at %.1f s\n", clock_);
  }

  void resume(DriverFrame& f) {
    paused_ = false;
    const DemoFrame now = evaluateTimeline(timeline_, envs_, userEnv_, clock_);
    yawOffset_ = f.camera.yawDeg - (f.home.yawDeg + now.yawDeg);  // the orbit carries on from the user's view
    if (!added_) added_ = f.settings;
    ViewerSettings timeline;
    timeline.shading = now.shading;
    addedFieldsBase(f.settings, timeline, *added_);  // and the fields the timeline adds to, as the orbit
    shownEnv_.clear();  // the timeline's environment again, whatever the user opened meanwhile
    f.settings.showPanel = false;
    if (f.verbose) std::fprintf(stderr, "diffenv: demo resumed at %.1f s\n", clock_);
  }

  DemoOptions options_;
  std::string userEnv_;
  DemoTimeline timeline_;
  std::vector<KnownEnv> envs_;
  std::map<std::string, std::shared_future<Environment>> loading_;  // by spec, started ahead of use
  std::map<std::string, std::string> failed_;                       // spec -> error, reported once
  std::string shownEnv_;  // spec of the environment the demo put on the renderer
  double clock_ = 0.0;    // demo time: advances only while playing
  double lastNow_ = -1.0;
  bool paused_ = false;
  double yawOffset_ = 0.0;  // where the user left the orbit, kept on resume
  // What the timeline's added fields (the environment's turn) add to: the viewer's values at the first frame,
  // where the user left them on resume (as the orbit).
  std::optional<ViewerSettings> added_;
  bool haveCursor_ = false;
  double cursorX_ = 0.0, cursorY_ = 0.0;
  DemoFrame frame_;
};

}  // namespace

std::unique_ptr<ViewerDriver> createDemoPlayer(const DemoOptions& o, const std::string& userEnv) {
  return std::make_unique<DemoPlayer>(o, userEnv);
}

}  // namespace diffenv
