// ui.cpp — the panel's widgets. Moving the roughness slider selects the uniform source.
#include "app/viewer/ui.h"

#include <algorithm>
#include <cfloat>
#include <cstdio>
#include <string>
#include <vector>

#include <imgui.h>
#include <imgui_stdlib.h>

#include "app/cli/settings_table.h"
#include "renderer/core/settings.h"
#include "shading_params.h"

namespace diffenv {

namespace {

const ImVec4 kRed(1.0f, 0.45f, 0.4f, 1.0f);
const ImVec4 kGreen(0.5f, 0.9f, 0.5f, 1.0f);
const ImVec4 kDim(0.65f, 0.65f, 0.65f, 1.0f);

// An empty field opens `whenEmpty` (the built-in sphere or environment).
void fileRow(const char* label, const std::string& shown, bool loading, const std::string& error, std::string& field,
             std::string& request, const char* hint, const char* whenEmpty) {
  ImGui::Text("%s: %s%s", label, shown.c_str(), loading ? "  (loading...)" : "");
  ImGui::PushID(label);
  ImGui::SetNextItemWidth(-60.0f);
  bool enter = ImGui::InputTextWithHint("##path", hint, &field, ImGuiInputTextFlags_EnterReturnsTrue);
  ImGui::SameLine();
  if ((ImGui::Button("Open") || enter) && !loading) request = field.empty() ? whenEmpty : field;
  ImGui::PopID();
  if (!error.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, kRed);
    ImGui::TextWrapped("%s", error.c_str());
    ImGui::PopStyleColor();
  }
}

void accumulationSection(ViewerSettings& s, const ViewerStatus& st) {
  settingWidget(s, "accumulate");
  unsigned long long samples = (unsigned long long)st.accumulated * s.shading.samples;
  const bool done = s.accumulate && st.accumulated >= st.frameLimit;
  ImGui::TextColored(done ? kGreen : ImGui::GetStyleColorVec4(ImGuiCol_Text),
                     "accumulated: %u frames x %u spp = %llu samples", st.accumulated, s.shading.samples, samples);
  if (done && ImGui::IsItemHovered())
    ImGui::SetTooltip(
        st.converged ? "another frame would not change the display: resting" : "stopped at the frame limit (%u)",
        st.frameLimit);
  if (!st.convergence.empty()) ImGui::TextColored(st.converged ? kGreen : kDim, "%s", st.convergence.c_str());
  settingWidget(s, "previewScale");  // with the frame budget off
}

void statsSection(const ViewerStatus& st) {
  float last = st.frameMs.empty() ? 0.0f : st.frameMs.back();
  float avg = 0.0f;
  for (float v : st.frameMs) avg += v;
  if (!st.frameMs.empty()) avg /= float(st.frameMs.size());
  ImGui::Text("frame %.1f ms (%.1f fps)", last, avg > 0.0f ? 1000.0f / avg : 0.0f);
  if (st.gpuMs > 0.0f) {
    ImGui::SameLine();
    ImGui::Text("  GPU %.1f ms", st.gpuMs);
  }
  if (!st.frameMs.empty()) {
    float top = *std::max_element(st.frameMs.begin(), st.frameMs.end());
    ImGui::PlotLines("##frametimes", st.frameMs.data(), int(st.frameMs.size()), 0, nullptr, 0.0f, top * 1.1f,
                     ImVec2(ImGui::GetFontSize() * 20.0f, 40.0f));
  }
  ImGui::PushStyleColor(ImGuiCol_Text, kDim);
  ImGui::TextWrapped("%ux%u%s  %s, %s", st.targetWidth, st.targetHeight, st.preview ? " (preview)" : "",
                     st.device.c_str(), st.presentMode.c_str());
  ImGui::PopStyleColor();
}

void buttonsRow(ViewerSettings& s, UiRequests& req) {
  settingWidget(s, "screenshotScale");
  if (ImGui::Button("Screenshot PNG")) req.screenshotPng = true;
  ImGui::SameLine();
  if (ImGui::Button("EXR")) req.screenshotExr = true;
  ImGui::SameLine();
  if (ImGui::Button("Frame")) req.frameModel = true;
  ImGui::SameLine();
  if (ImGui::Button("Reset")) req.resetCamera = true;
}

// The last screenshot and shader reload, at the top where they are seen.
void messagesSection(const ViewerStatus& st) {
  if (!st.screenshotMessage.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, st.screenshotFailed ? kRed : kGreen);
    ImGui::TextWrapped("%s", st.screenshotMessage.c_str());
    ImGui::PopStyleColor();
  }
  if (!st.shaderMessage.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, st.shaderFailed ? kRed : kGreen);
    ImGui::TextWrapped("%s", st.shaderMessage.c_str());
    ImGui::PopStyleColor();
  }
}

// The controller's row: on/off, the target, pinning, and what it chose for the last frame.
void budgetSection(ViewerSettings& s, const ViewerStatus& st) {
  const FrameBudget& b = s.budget;
  settingWidgets(s, "frame budget");
  const RenderChoice& c = st.choice;
  ImGui::PushStyleColor(ImGuiCol_Text, kDim);
  if (!b.enabled) ImGui::TextWrapped("off: preview scale while dragging");
  else if (c.interactive)
    ImGui::TextWrapped("moving: %s %u spp at %ux%u (%.0f%%), predicted %.0f ms", methodName(c.method), c.samples,
                       st.targetWidth, st.targetHeight, c.scale * 100.0f, st.predictedMs);
  else
    ImGui::TextWrapped("still: refining %s %u spp at %ux%u", methodName(c.method), c.samples, st.targetWidth,
                       st.targetHeight);
  ImGui::PopStyleColor();
}

}  // namespace

bool settingWidget(ViewerSettings& s, const Setting& row) {
  const SettingWidget& w = row.widget;
  if (w.kind == SettingWidget::None || (w.shown && !w.shown(s))) return false;
  const ImGuiSliderFlags flags = ImGuiSliderFlags_AlwaysClamp | (w.logarithmic ? ImGuiSliderFlags_Logarithmic : 0);
  const double now = settingNumber(row, s);
  bool changed = false;
  double v = now;
  switch (w.kind) {
    case SettingWidget::Slider:
      if (row.kind() == SettingKind::Whole) {
        int i = int(now);
        changed = ImGui::SliderInt(w.label, &i, int(w.lo), int(w.hi), w.format, flags);
        v = i;
      } else {
        float f = float(now);
        const char* format = w.zeroFormat && f == 0.0f ? w.zeroFormat : w.format;
        changed = ImGui::SliderFloat(w.label, &f, float(w.lo), float(w.hi), format, flags);
        v = f;
      }
      break;
    case SettingWidget::Checkbox: {
      bool b = now != 0.0;
      changed = ImGui::Checkbox(w.label, &b);
      v = b ? 1.0 : 0.0;
      break;
    }
    case SettingWidget::Combo: {
      std::vector<const char*> labels = w.labels;
      if (labels.empty()) labels.assign(settingNames(row).begin(), settingNames(row).end());
      int i = int(now);
      changed = ImGui::Combo(w.label, &i, labels.data(), int(labels.size()));
      v = i;
      break;
    }
    case SettingWidget::None: break;
  }
  if (w.tooltip && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", w.tooltip);
  if (changed) setSettingNumber(row, s, v);
  return changed;
}

bool settingWidget(ViewerSettings& s, const char* key) { return settingWidget(s, setting(key)); }

bool settingWidgets(ViewerSettings& s, const char* section) {
  bool changed = false;
  for (const Setting& row : settingTable())
    if (row.widget.section && std::string(row.widget.section) == section) changed = settingWidget(s, row) || changed;
  return changed;
}

void setSliderRoughness(ShadingSettings& sh, float roughness) {
  sh.uniformRoughness = std::clamp(roughness, 0.0f, 1.0f);
  sh.roughnessMode = RoughnessMode::Uniform;
}

void setRoughnessSource(ShadingSettings& sh, RoughnessMode mode) { sh.roughnessMode = mode; }

UiRequests drawPanel(ViewerSettings& s, const ViewerStatus& st, UiText& text) {
  UiRequests req;
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  // A fixed width (long paths wrap), at most the window's height (then it scrolls).
  const float width = ImGui::GetFontSize() * 28.0f;
  ImGui::SetNextWindowSizeConstraints(ImVec2(width, 0),
                                      ImVec2(width, std::max(100.0f, ImGui::GetIO().DisplaySize.y - 16.0f)));
  ImGui::Begin("diffenv", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  ImGui::PushItemWidth(ImGui::GetFontSize() * 12.0f);
  messagesSection(st);
  if (ImGui::CollapsingHeader("files", ImGuiTreeNodeFlags_DefaultOpen)) {
    fileRow("Model", st.modelName, st.loadingModel, st.modelError, text.modelPath, req.openModel,
            ".gltf/.glb or sphere", "sphere");
    fileRow("Environment", st.envName, st.loadingEnv, st.envError, text.envPath, req.openEnv,
            ".hdr/.exr, name, or empty", "builtin");
    ImGui::TextColored(kDim, "or drop a file on the window");
  }
  if (ImGui::CollapsingHeader("shading", ImGuiTreeNodeFlags_DefaultOpen)) {
    settingWidgets(s, "shading");
    accumulationSection(s, st);
  }
  if (ImGui::CollapsingHeader("display", ImGuiTreeNodeFlags_DefaultOpen)) settingWidgets(s, "display");
  if (ImGui::CollapsingHeader("statistics", ImGuiTreeNodeFlags_DefaultOpen)) statsSection(st);
  buttonsRow(s, req);
  if (ImGui::CollapsingHeader("help")) {
    ImGui::TextColored(
        kDim,
        "left drag: orbit  right/middle: pan\nwheel: zoom  F: frame  R: reset\nP: PNG  Shift+P: EXR screenshot\n"
        "C: the model's cameras  Ctrl+1..9 / 1..9: bookmarks\n"
        "H: panel  F11: fullscreen  Esc: quit");
    if (!st.shaderDir.empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, kDim);
      ImGui::TextWrapped("hot reload: %s", st.shaderDir.c_str());
      ImGui::PopStyleColor();
    }
    if (!st.settingsPath.empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, kDim);
      ImGui::TextWrapped("settings: %s", st.settingsPath.c_str());
      ImGui::PopStyleColor();
    }
  }
  // Last, so that the widgets above keep their places (the window tests click at them).
  if (ImGui::CollapsingHeader("frame budget", ImGuiTreeNodeFlags_DefaultOpen)) budgetSection(s, st);
  ImGui::PopItemWidth();
  const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
  req.panelMin[0] = pos.x, req.panelMin[1] = pos.y;
  req.panelMax[0] = pos.x + size.x, req.panelMax[1] = pos.y + size.y;
  ImGui::End();
  return req;
}

}  // namespace diffenv
