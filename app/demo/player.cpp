// player.cpp — the demo player in the viewer loop, and the ImGui captions and figure labels.
#include "app/demo/player.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>
#include <map>
#include <optional>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/cli/figures.h"
#include "app/cli/text_overlay.h"
#include "app/demo/layout.h"
#include "app/demo/timeline.h"
#include "app/viewer/session.h"
#include "renderer/core/result.h"

namespace diffenv {

struct DemoPlayer {
  DemoTimeline timeline;
  std::vector<KnownEnv> envs;
  std::string userEnv;
  std::map<std::string, std::shared_future<Environment>> loading;  // by spec, started ahead of use
  std::map<std::string, std::string> failed;                       // spec -> error, reported once
  std::string shownEnv;  // spec of the environment the demo put on the renderer
  double clock = 0.0;    // demo time: advances only while playing
  double lastNow = -1.0;
  bool paused = false;
  double yawOffset = 0.0;  // where the user left the orbit, kept on resume
  // The environment rotation the timeline's env_rotation_deg adds to: the viewer's at the first frame,
  // where the user left it on resume (as the orbit).
  std::optional<double> envRotationOffset;
  bool haveCursor = false;
  double cursorX = 0.0, cursorY = 0.0;
  DemoFrame frame;
};

namespace {

constexpr double kCursorSlack = 3.0;  // window pixels of pointer motion that still count as "not moved"
constexpr double kMaxStep = 0.5;      // seconds the demo clock advances per frame at most (slow frames)

double measuredFps(const ViewerStatus& st) {
  if (st.frameMs.empty()) return 0.0;
  double avg = 0.0;
  for (float v : st.frameMs) avg += v;
  avg /= double(st.frameMs.size());
  return avg > 0.0 ? 1000.0 / avg : 0.0;
}

constexpr double kPrefetchSeconds = 4.0;  // environments load on a worker this long before they are shown

std::shared_future<Environment>& prefetch(DemoPlayer& d, const KnownEnv& k) {
  auto it = d.loading.find(k.spec);
  if (it == d.loading.end())
    it = d.loading.emplace(k.spec, std::async(std::launch::async, loadEnvironmentOption, k.spec).share()).first;
  return it->second;
}

// The environment for `k`, waiting for its load if it is still running; nullptr if it failed.
const Environment* environmentFor(DemoPlayer& d, const KnownEnv& k) {
  std::shared_future<Environment>& f = prefetch(d, k);
  try {
    return &f.get();
  } catch (const InputError& e) {
    if (!d.failed.count(k.spec))
      std::fprintf(stderr, "diffenv: warning: demo: skipping %s: %s\n", k.name.c_str(), e.message.c_str());
    d.failed[k.spec] = e.message;
  }
  return nullptr;
}

void apply(ViewerSession& s, DemoPlayer& d) {
  d.frame = evaluateTimeline(d.timeline, d.envs, d.userEnv, d.clock);
  if (!d.envRotationOffset) d.envRotationOffset = s.settings.shading.envRotationDeg;
  ShadingSettings base = s.settings.shading;
  base.envRotationDeg = float(*d.envRotationOffset);
  s.settings.shading = applyDemoShading(base, d.frame.shading);
  double yaw = std::fmod(s.home.yawDeg + d.frame.yawDeg + d.yawOffset, 360.0);
  s.camera.yawDeg = yaw < -180.0 ? yaw + 360.0 : yaw > 180.0 ? yaw - 360.0 : yaw;
  if (d.frame.env.spec != d.shownEnv && !d.failed.count(d.frame.env.spec)) {
    if (const Environment* env = environmentFor(d, d.frame.env)) {
      try {
        setEnvironment(s.renderer, *env);
        s.status.envName = d.frame.env.name;
        s.status.envError.clear();
      } catch (const InputError& e) {
        d.failed[d.frame.env.spec] = e.message;
        std::fprintf(stderr, "diffenv: warning: demo: skipping %s: %s\n", d.frame.env.name.c_str(), e.message.c_str());
      }
    }
    d.shownEnv = d.frame.env.spec;
  }
  const KnownEnv ahead = evaluateTimeline(d.timeline, d.envs, d.userEnv, d.clock + kPrefetchSeconds).env;
  if (!d.failed.count(ahead.spec)) prefetch(d, ahead);
}

void pause(ViewerSession& s, DemoPlayer& d) {
  d.paused = true;
  s.settings.showPanel = true;  // the controls are the user's now
  if (s.options->verbose) std::fprintf(stderr, "diffenv: demo paused at %.1f s\n", d.clock);
}

void resume(ViewerSession& s, DemoPlayer& d) {
  d.paused = false;
  const DemoFrame f = evaluateTimeline(d.timeline, d.envs, d.userEnv, d.clock);
  d.yawOffset = s.camera.yawDeg - (s.home.yawDeg + f.yawDeg);  // the orbit carries on from the user's view
  d.envRotationOffset = wrapDegrees(double(s.settings.shading.envRotationDeg) - double(f.shading.envRotationDeg));
  d.shownEnv.clear();  // the timeline's environment again, whatever the user opened meanwhile
  s.settings.showPanel = false;
  if (s.options->verbose) std::fprintf(stderr, "diffenv: demo resumed at %.1f s\n", d.clock);
}

void drawLine(ImDrawList* dl, ImFont* font, const CaptionLine& l, float toWindow) {
  if (l.text.empty()) return;
  const float x = float(l.x) * toWindow, y = float(l.y) * toWindow, pad = float(l.padding) * toWindow;
  const float w = float(l.width) * toWindow, h = float(l.height) * toWindow;
  dl->AddRectFilled(ImVec2(x - pad, y - pad), ImVec2(x + w + pad, y + h + pad),
                    IM_COL32(0, 0, 0, int(kCaptionBoxOpacity * 255.0f + 0.5f)));
  dl->AddText(font, float(textHeight(l.pixelSize)) * toWindow, ImVec2(x, y), IM_COL32_WHITE, l.text.c_str());
}

void drawLabels(ViewerSession& s, ImDrawList* dl, ImFont* font, float fbW, float fbH, float toWindow) {
  if (s.settings.shading.roughnessMode != RoughnessMode::Material || !isNamedScene(s.settings.model)) return;
  SceneOptions o;
  o.scene = s.settings.model;
  const std::vector<FigureLabel> labels = figureLabels(o);
  if (labels.empty()) return;
  const uint32_t tw = std::max(1u, s.renderer.target.width), th = std::max(1u, s.renderer.target.height);
  const CameraMatrices m = cameraMatrices(s.camera, int(tw), int(th));
  const int size = std::max(kMinTextPixels, int(std::lround(fbH / 20.0)));
  for (const FigureLabel& l : labels) {
    glm::dvec2 px;
    if (!projectToPixel(m, l.anchor, int(fbW), int(fbH), px)) continue;
    const float w = float(textWidth(l.text, size)), h = float(textHeight(size));
    const float x = float(px.x) - w / 2, y = float(px.y);
    const float o1 = std::max(1.0f, float(size) / 13.0f);
    for (int dy = -1; dy <= 1; ++dy)  // a dark outline, as in the PNG labels
      for (int dx = -1; dx <= 1; ++dx)
        if (dx || dy)
          dl->AddText(font, h * toWindow, ImVec2((x + dx * o1) * toWindow, (y + dy * o1) * toWindow),
                      IM_COL32(0, 0, 0, 217), l.text.c_str());
    dl->AddText(font, h * toWindow, ImVec2(x * toWindow, y * toWindow), IM_COL32_WHITE, l.text.c_str());
  }
}

}  // namespace

std::shared_ptr<DemoPlayer> createDemoPlayer(const ViewerOptions& o) {
  auto d = std::make_shared<DemoPlayer>();
  d->timeline = loadTimeline(demoTimelinePath(o.demo));
  d->userEnv = o.scene.env;
  d->envs = knownEnvironments(o.scene.env);
  return d;
}

bool demoPaused(const DemoPlayer& d) { return d.paused; }

void updateDemo(ViewerSession& s, const WindowInput& in, double now) {
  DemoPlayer& d = *s.demo;
  bool toggle = false, other = false;
  for (const KeyPress& k : in.keys) {
    if (k.key == GLFW_KEY_SPACE) toggle = true;
    else if (k.key != GLFW_KEY_ESCAPE && k.key != GLFW_KEY_F11) other = true;
  }
  bool moved = in.orbitDx || in.orbitDy || in.panDx || in.panDy || in.scroll || in.dragging || !in.drops.empty();
  // A pointer that moves over the window counts too, beyond a little slack (WindowInput's cursor).
  if (d.haveCursor && in.hovered &&
      std::fabs(in.cursorX - d.cursorX) + std::fabs(in.cursorY - d.cursorY) > kCursorSlack)
    moved = true;
  d.haveCursor = true;
  d.cursorX = in.cursorX;
  d.cursorY = in.cursorY;

  if (!d.paused && (toggle || other || moved)) pause(s, d);
  else if (d.paused && toggle) resume(s, d);
  const double dt = d.lastNow < 0.0 ? 0.0 : std::clamp(now - d.lastNow, 0.0, kMaxStep);
  d.lastNow = now;
  if (d.paused) return;
  d.clock += dt;
  s.settings.showPanel = false;
  apply(s, d);
}

void drawViewerOverlays(ViewerSession& s) {
  const ImGuiIO& io = ImGui::GetIO();
  const float toWindow = io.DisplayFramebufferScale.x > 0.0f ? 1.0f / io.DisplayFramebufferScale.x : 1.0f;
  const float fbW = io.DisplaySize.x / toWindow, fbH = io.DisplaySize.y / toWindow;
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  ImFont* font = s.imgui.captionFont ? s.imgui.captionFont : ImGui::GetFont();
  drawLabels(s, dl, font, fbW, fbH, toWindow);
  if (!s.demo) return;
  DemoPlayer& d = *s.demo;
  const double fps = measuredFps(s.status);
  DemoFrame shown = d.frame;
  shown.shading = s.settings.shading;  // paused: what the user has set
  shown.env.name = s.status.envName;
  DemoCaption c = demoCaption(shown, fps, 1);
  if (d.paused) c.title = "Paused - Space resumes the demo";
  const DemoLayout layout = demoLayout(int(fbW), int(fbH), c);
  drawLine(dl, font, layout.stats, toWindow);
  drawLine(dl, font, layout.title, toWindow);
}

}  // namespace diffenv
