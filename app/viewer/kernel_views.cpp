// kernel_views.cpp — the debug view's legend, the split, cone and error views in the window: panel section,
// divider, heat map, inset.
#include "app/viewer/kernel_views.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/cli/compare.h"
#include "app/viewer/session.h"
#include "app/viewer/ui.h"
#include "renderer/core/parallel.h"
#include "renderer/core/shading.h"

namespace diffenv {

namespace sh = shading;

namespace {

const ImVec4 kRed(1.0f, 0.45f, 0.4f, 1.0f);
const ImVec4 kDim(0.65f, 0.65f, 0.65f, 1.0f);
constexpr ImU32 kReflectionColor = IM_COL32(80, 220, 255, 255);  // r
constexpr ImU32 kAxisColor = IM_COL32(255, 220, 60, 255);        // b
constexpr ImU32 kRimColor = IM_COL32(255, 255, 255, 230);        // the cone's rim
constexpr ImU32 kSampleColor = IM_COL32(255, 70, 200, 255);      // sample directions
constexpr int kThumbW = 128, kThumbH = 64;                       // the inset's cells
constexpr size_t kMaxDots = 1024;

ImU32 inferno(double x, float alpha) {
  float rgb[3];
  infernoColor(x, rgb);
  return ImGui::ColorConvertFloat4ToU32(ImVec4(rgb[0], rgb[1], rgb[2], alpha));
}

// The target column where the split view's right side begins (the width when the split is off).
uint32_t splitColumn(const Renderer& r) {
  if (r.splitAt < 0.0f) return r.target.width;
  return std::min(r.target.width, uint32_t(std::lround(std::min(r.splitAt, 1.0f) * r.target.width)));
}

// ---- debug views (--view) ---------------------------------------------------------------------------------

// The view's combo and its legend: the cone view's colour bar (kernel.glsl's turboColor, as the view draws it),
// the roughness view's grey ramp, what the normal and UV views' channels hold.
void debugViewSection(ViewerSession& s) {
  settingWidgets(s.settings, "debug view");
  const uint32_t view = s.settings.shading.view;
  if (view == DE_VIEW_SHADED) return;
  if (view == DE_VIEW_NORMAL || view == DE_VIEW_UV) {
    ImGui::TextColored(kDim, view == DE_VIEW_NORMAL ? "RGB = 0.5 n + 0.5 (world space, after the normal map)"
                                                    : "R = fract(u), G = fract(v) (TEXCOORD_0)");
    return;
  }
  const float w = ImGui::GetFontSize() * 16.0f, h = ImGui::GetFontSize() * 0.8f;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  constexpr int kSteps = 48;
  for (int i = 0; i < kSteps; ++i) {
    const double t = (i + 0.5) / kSteps;
    const glm::dvec3 c = sh::debugViewDisplay(view, t, glm::dvec3(0.0), glm::dvec2(0.0));
    dl->AddRectFilled(ImVec2(p.x + w * i / kSteps, p.y), ImVec2(p.x + w * (i + 1) / kSteps + 0.5f, p.y + h),
                      ImGui::ColorConvertFloat4ToU32(ImVec4(float(c.x), float(c.y), float(c.z), 1.0f)));
  }
  ImGui::Dummy(ImVec2(w, h));
  const bool cone = view == DE_VIEW_CONE;
  ImGui::TextColored(kDim, cone ? "0 deg" : "t = 0");
  ImGui::SameLine(w * 0.5f - ImGui::GetFontSize() * 1.5f);
  ImGui::TextColored(kDim, cone ? "45 deg" : "0.5");
  ImGui::SameLine(w - ImGui::GetFontSize() * 2.0f);
  ImGui::TextColored(kDim, cone ? "90 deg" : "1");
  ImGui::TextColored(kDim, cone ? "the cone's half-angle t pi/2" : "roughness t handed to the kernel");
}

// ---- split view ----------------------------------------------------------------------------------------

void splitSection(ViewerSession& s) {
  settingWidgets(s.settings, "split view");
}

// The divider line, the names of the two sides, and a grip to drag it by (an ImGui window, so dragging it
// does not orbit the camera).
void divider(ViewerSession& s) {
  ViewSettings& v = s.settings.views;
  const ImGuiIO& io = ImGui::GetIO();
  const float x = v.splitPosition * io.DisplaySize.x, h = io.DisplaySize.y;
  ImDrawList* bg = ImGui::GetBackgroundDrawList();
  bg->AddLine(ImVec2(x, 0), ImVec2(x, h), IM_COL32(0, 0, 0, 200), 3.0f);
  bg->AddLine(ImVec2(x, 0), ImVec2(x, h), IM_COL32(255, 255, 255, 220), 1.0f);
  const char* left = methodName(s.settings.shading.method);
  const char* right = methodName(v.splitMethod);
  const float pad = 8.0f, ty = h - ImGui::GetFontSize() - pad;
  auto label = [&](const char* text, float lx) {
    const ImVec2 size = ImGui::CalcTextSize(text);
    bg->AddRectFilled(ImVec2(lx - 3, ty - 2), ImVec2(lx + size.x + 3, ty + size.y + 2), IM_COL32(0, 0, 0, 160));
    bg->AddText(ImVec2(lx, ty), IM_COL32(255, 255, 255, 255), text);
  };
  label(left, x - pad - ImGui::CalcTextSize(left).x);
  label(right, x + pad);
  const float gw = 14.0f, gh = 72.0f;
  ImGui::SetNextWindowPos(ImVec2(x - gw * 0.5f, h * 0.5f - gh * 0.5f));
  ImGui::SetNextWindowSize(ImVec2(gw, gh));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowMinSize, ImVec2(1, 1));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowBorderSize, 0.0f);
  ImGui::Begin("##split divider", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoFocusOnAppearing);
  ImGui::InvisibleButton("##grip", ImVec2(gw, gh));
  const bool active = ImGui::IsItemActive(), hovered = ImGui::IsItemHovered();
  if (active) v.splitPosition = std::clamp(v.splitPosition + io.MouseDelta.x / io.DisplaySize.x, 0.05f, 0.95f);
  if (active || hovered) ImGui::SetMouseCursor(ImGuiMouseCursor_ResizeEW);
  const ImVec2 p = ImGui::GetWindowPos();
  ImGui::GetWindowDrawList()->AddRectFilled(p, ImVec2(p.x + gw, p.y + gh),
                                            active ? IM_COL32(255, 220, 60, 255) : IM_COL32(230, 230, 230, 220), 4.0f);
  ImGui::End();
  ImGui::PopStyleVar(3);
}

// The renderer draws what the settings say; a change restarts the running mean.
void applySplit(ViewerSession& s) {
  const ViewSettings& v = s.settings.views;
  const float at = v.splitView && !s.driver ? v.splitPosition : -1.0f;
  Renderer& r = s.renderer;
  if (at != r.splitAt || (at >= 0.0f && v.splitMethod != r.splitMethod)) {
    r.splitAt = at;
    r.splitMethod = v.splitMethod;
    r.accumulated = 0;
  }
}

// ---- error view --------------------------------------------------------------------------------------

ErrorKey keyOf(const ViewerSession& s) {
  ErrorKey k;
  k.viewProj = s.shown->camera.viewProj;
  k.eye = s.shown->camera.eye;
  k.shading = s.shown->shading;
  k.width = s.renderer.target.width;
  k.height = s.renderer.target.height;
  k.k = s.settings.views.errorReduction;
  k.sceneGen = s.views.sceneGen;
  k.envGen = s.views.envGen;
  return k;
}

void collectJob(ViewerSession& s) {
  ErrorView& e = s.views.error;
  if (!e.job || !e.job->done()) return;
  if (!e.job->error().empty()) {
    e.message = e.job->error();
    std::fprintf(stderr, "diffenv: error view: %s\n", e.message.c_str());
  } else if (!e.job->image().rgba.empty()) {
    e.reference = std::move(e.job->image());
    e.referenceSeconds = e.job->seconds();
    if (s.options->verbose)
      std::fprintf(stderr, "diffenv: error view: reference %dx%d in %.2f s on %d thread%s at idle priority\n",
                   e.grid.width, e.grid.height, e.referenceSeconds, e.threads, e.threads == 1 ? "" : "s");
  }
  e.job.reset();
}

void updateErrorView(ViewerSession& s, double now) {
  ErrorView& e = s.views.error;
  std::erase_if(e.retired, [](const std::unique_ptr<ReferenceJob>& j) { return j->done(); });
  if (!s.settings.views.errorView || s.driver || !s.views.scene || !s.views.env || !s.shown) {
    if (e.key) resetErrorView(e);
    return;
  }
  const ErrorKey k = keyOf(s);
  if (e.key && !(*e.key == k)) resetErrorView(e);  // any change cancels
  const bool still = !s.status.preview && now - s.lastChange > 0.3 && now - s.lastScroll > 0.3;
  if (!e.key && still && s.renderer.accumulated > 0) {
    e.grid = errorGrid(int(k.width), int(k.height), k.k);
    e.threads =
        referenceThreads(unsigned(hardwareThreads()), s.ctx.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU,
                         std::getenv("LP_NUM_THREADS"));
    e.job = std::make_unique<ReferenceJob>(
        s.views.scene, s.views.env, s.shown->camera, k.shading, int(k.width), int(k.height), e.grid, e.threads,
        [] { glfwPostEmptyEvent(); }, int(s.ctx.properties.limits.subPixelPrecisionBits));
    e.key = k;
    e.message.clear();
  }
  collectJob(s);
  if (!e.reference) return;
  const uint32_t frames = s.renderer.accumulated;
  const bool settled = frames >= s.status.frameLimit;
  if (frames > 0 && frames != e.estimateFrames && (settled || now - e.lastReadback >= 1.0)) {
    e.estimate = sampleGrid(readbackTarget(s.renderer), e.grid);
    e.estimateFrames = frames;
    e.lastReadback = now;
    e.figures.reset();
  }
  if (e.estimate.rgba.empty() || (e.figures && e.figuresDisplay == s.settings.display)) return;
  Result<ErrorFigures> f = errorFigures(e.estimate, *e.reference, s.settings.display);
  if (!f) {
    e.message = f.error();
    return;
  }
  e.figures = f.take();
  e.figuresDisplay = s.settings.display;
  if (!s.options->verbose) return;
  std::string sides;
  if (const uint32_t split = splitColumn(s.renderer); split < e.key->width) {
    const int g = firstGridColumnAt(e.grid, split);
    char buf[96];
    std::snprintf(buf, sizeof buf, " left=%.2f right=%.2f",
                  psnrOfColumns(e.figures->map, e.grid.width, e.grid.height, 0, g),
                  psnrOfColumns(e.figures->map, e.grid.width, e.grid.height, g, e.grid.width));
    sides = buf;
  }
  std::fprintf(stderr, "diffenv: error view: psnr=%.2f dB rmse=%.6g max=%.4g%s at %u frames (%dx%d reference)\n",
               e.figures->psnr, e.figures->rmse, e.figures->maxError, sides.c_str(), e.estimateFrames, e.grid.width,
               e.grid.height);
}

// The colour bar with its ends and middle, as compare --diff draws it.
void colourBar(double scale) {
  const float w = ImGui::GetFontSize() * 16.0f, h = ImGui::GetFontSize() * 0.8f;
  const ImVec2 p = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  constexpr int kSteps = 48;
  for (int i = 0; i < kSteps; ++i)
    dl->AddRectFilled(ImVec2(p.x + w * i / kSteps, p.y), ImVec2(p.x + w * (i + 1) / kSteps + 0.5f, p.y + h),
                      inferno((i + 0.5) / kSteps, 1.0f));
  ImGui::Dummy(ImVec2(w, h));
  ImGui::TextColored(kDim, "0");
  ImGui::SameLine(w * 0.5f - ImGui::GetFontSize());
  ImGui::TextColored(kDim, "%.3g", scale * 0.5);
  ImGui::SameLine(w - ImGui::GetFontSize() * 1.5f);
  ImGui::TextColored(kDim, "%.3g", scale);
}

void errorSection(ViewerSession& s) {
  const ViewSettings& v = s.settings.views;
  settingWidgets(s.settings, "error view");
  if (!v.errorView) return;
  const ErrorView& e = s.views.error;
  if (!e.message.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, kRed);
    ImGui::TextWrapped("%s", e.message.c_str());
    ImGui::PopStyleColor();
  }
  if (e.job) {
    ImGui::Text("reference %dx%d: %.0f%% (%d thread%s, idle priority)", e.grid.width, e.grid.height,
                e.job->progress() * 100.0, e.threads, e.threads == 1 ? "" : "s");
  } else if (!e.key) {
    ImGui::TextColored(kDim, "waiting for a still view");
  } else if (e.figures) {
    const ErrorFigures& f = *e.figures;
    if (std::isinf(f.psnr)) ImGui::Text("PSNR inf dB (identical)");
    else ImGui::Text("PSNR %.2f dB   RMSE %.4g", f.psnr, f.rmse);
    const uint32_t split = splitColumn(s.renderer);
    if (split < e.key->width) {  // each side of the split view on its own
      const int g = firstGridColumnAt(e.grid, split);
      ImGui::Text("left %s %.2f dB   right %s %.2f dB", methodName(s.renderer.method),
                  psnrOfColumns(f.map, e.grid.width, e.grid.height, 0, g), methodName(s.renderer.splitShading),
                  psnrOfColumns(f.map, e.grid.width, e.grid.height, g, e.grid.width));
    }
    ImGui::TextColored(kDim, "%u frames against the %dx%d reference (%.1f s)", e.estimateFrames, e.grid.width,
                       e.grid.height, e.referenceSeconds);
    colourBar(v.errorScale > 0.0f ? v.errorScale : (f.maxError > 0.0 ? f.maxError : 1.0));
  }
}

// Each reference pixel covers its k x k block of the target; equal neighbours in a row are one rectangle.
void drawHeatMap(const ViewerSession& s) {
  const ErrorView& e = s.views.error;
  if (!e.figures || !e.key) return;
  const ErrorFigures& f = *e.figures;
  const ImVec2 size = ImGui::GetIO().DisplaySize;
  const float sx = size.x / float(e.key->width), sy = size.y / float(e.key->height);
  const double scale =
      s.settings.views.errorScale > 0.0f ? s.settings.views.errorScale : (f.maxError > 0.0 ? f.maxError : 1.0);
  const float alpha = s.settings.views.errorOpacity;
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const int k = e.grid.k;
  for (int y = 0; y < e.grid.height; ++y) {
    const float y0 = float(y * k) * sy, y1 = float(std::min((y + 1) * k, int(e.key->height))) * sy;
    int x = 0;
    while (x < e.grid.width) {
      const ImU32 c = inferno(f.map[size_t(y) * e.grid.width + x] / scale, alpha);
      int end = x + 1;
      while (end < e.grid.width && inferno(f.map[size_t(y) * e.grid.width + end] / scale, alpha) == c) ++end;
      const float x1 = float(std::min(end * k, int(e.key->width))) * sx;
      dl->AddRectFilled(ImVec2(float(x * k) * sx, y0), ImVec2(x1, y1), c);
      x = end;
    }
  }
}

// ---- cone view -----------------------------------------------------------------------------------------

// A click (press and release without moving, not on a window of the panel) picks the pixel under it.
void pickOnClick(ViewerSession& s) {
  ConeView& c = s.views.cone;
  const ImGuiIO& io = ImGui::GetIO();
  // ImGui 1.86 sees one mouse state per frame, so a quick drag can look like a click to it; the camera
  // drawn before the press and after the release tells them apart.
  auto viewNow = [&] { return s.shown ? s.shown->camera.viewProj : glm::mat4(0.0f); };
  if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    c.pressOutsideUi = !io.WantCaptureMouse;
    c.pressX = io.MousePos.x, c.pressY = io.MousePos.y;
    c.pressView = viewNow();
  }
  if (!ImGui::IsMouseReleased(ImGuiMouseButton_Left) || !c.pressOutsideUi) return;
  c.pressOutsideUi = false;
  if (std::abs(io.MousePos.x - c.pressX) > 3.0f || std::abs(io.MousePos.y - c.pressY) > 3.0f) return;
  if (viewNow() != c.pressView) return;  // it orbited
  if (io.DisplaySize.x <= 0.0f || io.DisplaySize.y <= 0.0f) return;
  c.picked = true;
  c.fx = std::clamp(double(io.MousePos.x / io.DisplaySize.x), 0.0, 1.0);
  c.fy = std::clamp(double(io.MousePos.y / io.DisplaySize.y), 0.0, 1.0);
  c.key.clear();
}

void updatePick(ViewerSession& s) {
  ConeView& c = s.views.cone;
  KernelViews& k = s.views;
  if (!c.picked || !s.shown || !k.scene) return;
  const int w = int(s.renderer.target.width), h = int(s.renderer.target.height);
  c.px = uint32_t(std::min(w - 1, int(c.fx * w)));
  c.py = uint32_t(std::min(h - 1, int(c.fy * h)));
  if (!k.bvh || k.bvhGen != k.sceneGen) {
    k.bvh = std::make_unique<Bvh>(*k.scene);
    k.bvhGen = k.sceneGen;
  }
  // One ray and at most kMaxDots kernel samples: cheap enough to follow every change of the view.
  ShadingSettings shading = s.shown->shading;  // the estimator recorded at this pixel: its side of the split
  shading.method = c.px >= splitColumn(s.renderer) ? s.renderer.splitShading : s.renderer.method;
  c.method = shading.method;
  c.point = shadePixel(*k.scene, *k.bvh, s.shown->camera, w, h, int(c.px), int(c.py), shading);
  c.samples = coneSampleDirections(c.point, shading, c.px, c.py, std::max(1u, s.renderer.accumulated),
                                   double(s.renderer.env.height), kMaxDots);
  char key[96];
  std::snprintf(key, sizeof key, "%u,%u,%u,%u,%.9g", c.px, c.py, w, h, c.point.roughness);
  if (c.key != key && s.options->verbose) {
    const PixelShading& p = c.point;
    if (!p.hit) std::fprintf(stderr, "diffenv: cone view: pixel (%u, %u): background\n", c.px, c.py);
    else
      std::fprintf(stderr,
                   "diffenv: cone view: pixel (%u, %u): t=%.4f r=(%.4f, %.4f, %.4f) b=(%.4f, %.4f, %.4f) "
                   "alpha=%.2f deg, %s, %u samples x %u frames\n",
                   c.px, c.py, p.roughness, p.reflection.x, p.reflection.y, p.reflection.z, p.axis.x, p.axis.y,
                   p.axis.z, p.halfAngle * 180.0 / DE_PI, methodName(c.method), c.samples.perFrame, c.samples.frames);
  }
  c.key = key;
}

void cross(ImDrawList* dl, ImVec2 p, float r, ImU32 col) {
  dl->AddLine(ImVec2(p.x - r, p.y), ImVec2(p.x + r, p.y), IM_COL32(0, 0, 0, 255), 3.0f);
  dl->AddLine(ImVec2(p.x, p.y - r), ImVec2(p.x, p.y + r), IM_COL32(0, 0, 0, 255), 3.0f);
  dl->AddLine(ImVec2(p.x - r, p.y), ImVec2(p.x + r, p.y), col, 1.5f);
  dl->AddLine(ImVec2(p.x, p.y - r), ImVec2(p.x, p.y + r), col, 1.5f);
}

void coneWindow(ViewerSession& s) {
  ConeView& c = s.views.cone;
  const ImGuiIO& io = ImGui::GetIO();
  // The picked pixel, marked in the view.
  if (c.picked)
    cross(ImGui::GetBackgroundDrawList(), ImVec2(float(c.fx) * io.DisplaySize.x, float(c.fy) * io.DisplaySize.y), 8.0f,
          kReflectionColor);
  // At most 40% of the window's width: the view stays visible (and clickable) beside it.
  const float iw = std::min(ImGui::GetFontSize() * 26.0f, io.DisplaySize.x * 0.4f), ih = iw * 0.5f;
  // Pinned to the bottom right corner: it sizes itself to its contents, so a position fixed once would let it
  // grow off the window.
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - 8.0f, io.DisplaySize.y - 8.0f), ImGuiCond_Always,
                          ImVec2(1.0f, 1.0f));
  if (!ImGui::Begin(
          "cone view", nullptr,
          ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoMove)) {
    ImGui::End();
    return;
  }
  char thumbKey[64];
  std::snprintf(thumbKey, sizeof thumbKey, "%llu,%a,%u", (unsigned long long)s.views.envGen,
                double(s.settings.display.exposureEv), s.settings.display.tonemap);
  if (s.views.env && c.thumbKey != thumbKey) {
    c.thumb = environmentThumbnail(*s.views.env, kThumbW, kThumbH, s.settings.display);
    c.thumbKey = thumbKey;
  }
  const ImVec2 o = ImGui::GetCursorScreenPos();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const float cw = iw / kThumbW, ch = ih / kThumbH;
  for (int y = 0; y < kThumbH && !c.thumb.empty(); ++y)
    for (int x = 0; x < kThumbW; ++x)
      dl->AddRectFilled(ImVec2(o.x + x * cw, o.y + y * ch),
                        ImVec2(o.x + (x + 1) * cw + 0.5f, o.y + (y + 1) * ch + 0.5f), c.thumb[size_t(y) * kThumbW + x]);
  auto at = [&](glm::dvec2 uv) { return ImVec2(o.x + float(uv.x) * iw, o.y + float(uv.y) * ih); };
  auto atDir = [&](glm::dvec3 d) { return at(sh::dirToLatLong(d)); };
  const PixelShading& p = c.point;
  const bool show = c.picked && p.hit;
  if (show) {
    for (const glm::dvec3& d : c.samples.dirs) {
      const ImVec2 q = atDir(d);
      dl->AddRectFilled(ImVec2(q.x - 1.5f, q.y - 1.5f), ImVec2(q.x + 1.5f, q.y + 1.5f), kSampleColor);
    }
    for (const auto& line : coneOutline(p.axis, p.halfAngle, 256)) {
      std::vector<ImVec2> pts;
      for (const glm::dvec2& uv : line) pts.push_back(at(uv));
      dl->AddPolyline(pts.data(), int(pts.size()), kRimColor, 0, 1.5f);
    }
    cross(dl, atDir(p.reflection), 6.0f, kReflectionColor);
    const ImVec2 b = atDir(p.axis);
    dl->AddCircle(b, 5.0f, IM_COL32(0, 0, 0, 255), 16, 3.0f);
    dl->AddCircle(b, 5.0f, kAxisColor, 16, 1.5f);
  }
  ImGui::Dummy(ImVec2(iw, ih));
  // The text wraps at the inset's width: the window stays in its corner, off the view's middle.
  ImGui::PushTextWrapPos(ImGui::GetCursorPos().x + iw);
  auto line = [](const ImVec4& colour, const char* fmt, auto... args) {
    ImGui::PushStyleColor(ImGuiCol_Text, colour);
    ImGui::TextWrapped(fmt, args...);
    ImGui::PopStyleColor();
  };
  const ImVec4 text = ImGui::GetStyleColorVec4(ImGuiCol_Text);
  if (!c.picked) {
    line(kDim, "click a pixel of the model");
  } else if (!p.hit) {
    line(text, "pixel (%u, %u): the ray sees the environment", c.px, c.py);
  } else {
    line(text, "pixel (%u, %u)  t = %.3f  cone half-angle %.2f deg", c.px, c.py, p.roughness,
         p.halfAngle * 180.0 / DE_PI);
    line(ImGui::ColorConvertU32ToFloat4(kReflectionColor), "+ r = (%.3f, %.3f, %.3f)", p.reflection.x, p.reflection.y,
         p.reflection.z);
    line(ImGui::ColorConvertU32ToFloat4(kAxisColor), "o b = (%.3f, %.3f, %.3f)", p.axis.x, p.axis.y, p.axis.z);
    if (p.roughness <= 0.0) line(kDim, "t = 0: one lookup along r");
    else if (c.samples.lookupOnly) line(kDim, "prefiltered: one pyramid lookup along b of the kernel over the cone");
    else
      line(text, "dots: %s, %u samples x %u frame%s", methodName(c.method), c.samples.perFrame, c.samples.frames,
           c.samples.frames == 1 ? "" : "s");
  }
  ImGui::PopTextWrapPos();
  ImGui::End();
}

}  // namespace

void kernelViewsSetScene(KernelViews& k, Scene scene) {
  k.scene = std::make_shared<const Scene>(std::move(scene));
  ++k.sceneGen;
}

void kernelViewsSetEnvironment(KernelViews& k, Environment env) {
  k.env = std::make_shared<const Environment>(std::move(env));
  ++k.envGen;
}

void updateKernelViews(ViewerSession& s, double now) { updateErrorView(s, now); }

void drawKernelViews(ViewerSession& s) {
  if (s.driver) return;
  ViewSettings& v = s.settings.views;
  if (s.settings.showPanel) {
    ImGui::Begin("diffenv");  // appends this section to the panel
    ImGui::PushItemWidth(ImGui::GetFontSize() * 12.0f);
    if (ImGui::CollapsingHeader("kernel and error views", ImGuiTreeNodeFlags_DefaultOpen)) {
      debugViewSection(s);
      splitSection(s);
      settingWidgets(s.settings, "cone view");
      errorSection(s);
    }
    ImGui::PopItemWidth();
    ImGui::End();
  }
  if (v.errorView) drawHeatMap(s);
  if (v.splitView) divider(s);
  applySplit(s);
  if (v.coneView) {
    pickOnClick(s);
    updatePick(s);
    coneWindow(s);
  }
}

}  // namespace diffenv
