// cameras.cpp — the model's cameras and the bookmarks in the viewer: keys, the panel's section, the home camera.
#include "app/viewer/cameras.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "app/cli/bookmarks.h"
#include "app/viewer/session.h"
#include "renderer/core/strings.h"

namespace diffenv {

namespace fs = std::filesystem;

namespace {

size_t cameraCount(const ViewerSession& s) { return s.views.scene ? s.views.scene->cameras.size() : 0; }

void say(ViewerSession& s, const std::string& text) {
  s.status.cameraMessage = text;
  std::fprintf(stderr, "diffenv: %s\n", text.c_str());
}

void storeBookmark(ViewerSession& s, int slot) {
  OrbitCamera c = s.camera;
  const VkExtent2D e = s.presenter.swapchain.extent;
  // "Frame the model" (distance 0) kept as the distance it frames at now, so the bookmark is exact.
  if (!(c.distance > 0.0)) c.distance = framingDistance(c.fovYDeg, double(e.width) / double(std::max(1u, e.height)));
  s.settings.bookmarks[bookmarkKey(s.settings.model)][slot] = c;
  persistSettings(s);
  char text[160];
  std::snprintf(text, sizeof text, "bookmark %d stored (yaw %.1f, pitch %.1f, distance %.3f); %d returns to it", slot,
                c.yawDeg, c.pitchDeg, c.distance, slot);
  say(s, text);
}

void recallBookmark(ViewerSession& s, int slot) {
  auto m = s.settings.bookmarks.find(bookmarkKey(s.settings.model));
  if (m == s.settings.bookmarks.end() || !m->second.count(slot)) {
    say(s, "no bookmark " + std::to_string(slot) + " for this model (Ctrl+" + std::to_string(slot) + " stores one)");
    return;
  }
  s.camera = m->second.at(slot);
  say(s, "bookmark " + std::to_string(slot));
}

void cycleCamera(ViewerSession& s, int step) {
  const int n = int(cameraCount(s));
  if (n == 0) {
    say(s, "this model has no cameras of its own (C cycles through a glTF file's cameras)");
    return;
  }
  int current = s.settings.cameraIndex && *s.settings.cameraIndex < n ? *s.settings.cameraIndex : -1;
  int next = current + step;  // -1 (the orbit camera), 0 .. n - 1, round
  if (next >= n) next = -1;
  if (next < -1) next = n - 1;
  selectCamera(s, next);
}

}  // namespace

std::string bookmarkKey(const std::string& model) {
  const std::string e = lowerExtension(model);
  if (e != ".gltf" && e != ".glb") return model;
  std::error_code ec;
  fs::path a = fs::absolute(model, ec);
  return ec ? model : a.lexically_normal().string();
}

OrbitCamera withSceneCamera(const ViewerSession& s, const Scene& scene, OrbitCamera orbit) {
  const std::optional<int>& i = s.settings.cameraIndex;
  if (!i || *i < 0 || size_t(*i) >= scene.cameras.size()) return orbit;
  return orbitFromSceneCamera(scene.cameras[size_t(*i)], scene);
}

void selectCamera(ViewerSession& s, int index) {
  if (!s.views.scene) return;
  const Scene& scene = *s.views.scene;
  if (index >= int(scene.cameras.size())) return;
  if (index < 0) s.settings.cameraIndex.reset();
  else s.settings.cameraIndex = index;
  s.home = homeCameraFor(s, scene, s.settings.model);
  s.camera = s.home;
  if (index < 0) {
    say(s, "the orbit camera");
    return;
  }
  std::string note;
  orbitFromSceneCamera(scene.cameras[size_t(index)], scene, &note);
  say(s, "camera " + std::to_string(index) + ": " + scene.cameras[size_t(index)].name +
             (note.empty() ? "" : " (" + note + ")"));
}

bool cameraKey(ViewerSession& s, const KeyPress& k) {
  int slot = 0;
  if (k.key >= GLFW_KEY_1 && k.key <= GLFW_KEY_9) slot = k.key - GLFW_KEY_0;
  if (k.key >= GLFW_KEY_KP_1 && k.key <= GLFW_KEY_KP_9) slot = k.key - GLFW_KEY_KP_0;
  if (slot) {
    if (k.mods & GLFW_MOD_CONTROL) storeBookmark(s, slot);
    else recallBookmark(s, slot);
    return true;
  }
  if (k.key == GLFW_KEY_C && !(k.mods & (GLFW_MOD_CONTROL | GLFW_MOD_ALT | GLFW_MOD_SUPER))) {
    cycleCamera(s, k.mods & GLFW_MOD_SHIFT ? -1 : 1);
    return true;
  }
  return false;
}

void drawCameraPanel(ViewerSession& s) {
  if (s.driver || !s.settings.showPanel) return;
  ImGui::Begin("diffenv");  // appends this section to the panel
  if (ImGui::CollapsingHeader("cameras", ImGuiTreeNodeFlags_DefaultOpen)) {
    const size_t n = cameraCount(s);
    const std::optional<int>& current = s.settings.cameraIndex;
    if (n == 0) {
      ImGui::TextDisabled("the model has no cameras of its own");
    } else {
      if (ImGui::Selectable("orbit camera", !current || size_t(*current) >= n)) selectCamera(s, -1);
      for (size_t i = 0; i < n; ++i) {
        const SceneCamera& c = s.views.scene->cameras[i];
        const std::string label = std::to_string(i) + ": " + c.name + (c.orthographic ? " (orthographic)" : "");
        ImGui::PushID(int(i));
        if (ImGui::Selectable(label.c_str(), current && size_t(*current) == i)) selectCamera(s, int(i));
        ImGui::PopID();
      }
      ImGui::TextDisabled("C / Shift+C: next / previous camera");
    }
    ImGui::TextUnformatted("bookmarks:");
    auto m = s.settings.bookmarks.find(bookmarkKey(s.settings.model));
    for (int slot = 1; slot <= kBookmarkSlots; ++slot) {
      ImGui::SameLine();
      const bool stored = m != s.settings.bookmarks.end() && m->second.count(slot);
      ImGui::PushID(slot);
      if (stored && ImGui::SmallButton(std::to_string(slot).c_str())) recallBookmark(s, slot);
      if (!stored) ImGui::TextDisabled("%d", slot);
      ImGui::PopID();
    }
    ImGui::TextDisabled("Ctrl+1..9: store the view; 1..9: return to it");
    if (!s.status.cameraMessage.empty()) ImGui::TextWrapped("%s", s.status.cameraMessage.c_str());
  }
  ImGui::End();
}

}  // namespace diffenv
