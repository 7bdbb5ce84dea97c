// driver.cpp — the viewer's side of the driver interface (app/viewer/driver.h), and the text drawn over the
// image: a named scene's figure labels and the driver's captions.
#include "app/viewer/driver.h"

#include <algorithm>
#include <cmath>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/cli/figures.h"
#include "app/cli/text_overlay.h"
#include "app/viewer/session.h"

namespace diffenv {

namespace {

double measuredFps(const ViewerStatus& st) {
  if (st.frameMs.empty()) return 0.0;
  double avg = 0.0;
  for (float v : st.frameMs) avg += v;
  avg /= double(st.frameMs.size());
  return avg > 0.0 ? 1000.0 / avg : 0.0;
}

DriverFrame driverFrame(ViewerSession& s) {
  DriverFrame f{s.settings, s.camera, s.home, s.status.envName};
  f.fps = measuredFps(s.status);
  f.verbose = s.options->verbose;
  f.showEnvironment = [&s](const Environment& env, const std::string& name) {
    setEnvironment(s.renderer, env);
    s.status.envName = name;
    s.status.envError.clear();
  };
  return f;
}

DriverInput driverInput(const WindowInput& in) {
  DriverInput d;
  for (const KeyPress& k : in.keys) {
    if (k.key == GLFW_KEY_SPACE) d.space = true;
    else if (k.key != GLFW_KEY_ESCAPE && k.key != GLFW_KEY_F11) d.otherKey = true;
  }
  d.moved = in.orbitDx || in.orbitDy || in.panDx || in.panDy || in.scroll || in.dragging || !in.drops.empty();
  d.hovered = in.hovered;
  d.cursorX = in.cursorX;
  d.cursorY = in.cursorY;
  return d;
}

void drawBoxedLine(ImDrawList* dl, ImFont* font, const OverlayText& l, float toWindow) {
  if (l.text.empty()) return;
  const float x = float(l.x) * toWindow, y = float(l.y) * toWindow, pad = float(l.padding) * toWindow;
  const float w = float(l.width) * toWindow, h = float(l.height) * toWindow;
  dl->AddRectFilled(ImVec2(x - pad, y - pad), ImVec2(x + w + pad, y + h + pad),
                    IM_COL32(0, 0, 0, int(l.boxOpacity * 255.0f + 0.5f)));
  dl->AddText(font, float(textHeight(l.pixelSize)) * toWindow, ImVec2(x, y), IM_COL32_WHITE, l.text.c_str());
}

void drawLabels(ViewerSession& s, ImDrawList* dl, ImFont* font, float fbW, float fbH, float toWindow) {
  if (s.settings.shading.roughnessMode != RoughnessMode::Material || !isNamedScene(s.settings.model)) return;
  SceneOptions o;
  o.values.model = s.settings.model;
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

void driveViewer(ViewerSession& s, const WindowInput& in, double now) {
  DriverFrame f = driverFrame(s);
  s.driver->frame(f, driverInput(in), now);
}

void drawViewerOverlays(ViewerSession& s) {
  const ImGuiIO& io = ImGui::GetIO();
  const float toWindow = io.DisplayFramebufferScale.x > 0.0f ? 1.0f / io.DisplayFramebufferScale.x : 1.0f;
  const float fbW = io.DisplaySize.x / toWindow, fbH = io.DisplaySize.y / toWindow;
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  ImFont* font = s.imgui.captionFont ? s.imgui.captionFont : ImGui::GetFont();
  drawLabels(s, dl, font, fbW, fbH, toWindow);
  if (!s.driver) return;
  const DriverFrame f = driverFrame(s);
  for (const OverlayText& line : s.driver->overlay(f, int(fbW), int(fbH))) drawBoxedLine(dl, font, line, toWindow);
}

}  // namespace diffenv
