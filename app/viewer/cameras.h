// cameras.h — the viewer's cameras: the model's own (glTF cameras: the panel lists them, C / Shift+C cycle,
// --camera-index N starts there) and the bookmarks (Ctrl+1..9 store the view, 1..9 return to it; kept per model
// in the settings file).
#pragma once
#include <string>

#include "renderer/core/camera.h"
#include "renderer/core/scene.h"

namespace diffenv {

struct ViewerSession;
struct KeyPress;

// C, Shift+C, 1..9 and Ctrl+1..9 (the keypad's digits too): true when `k` was one of them.
bool cameraKey(ViewerSession& s, const KeyPress& k);
// Between ImGui::NewFrame and ImGui::Render: the panel's "cameras" section.
void drawCameraPanel(ViewerSession& s);
// `orbit`, or the model's camera settings.cameraIndex where the model has it (what R returns to).
OrbitCamera withSceneCamera(const ViewerSession& s, const Scene& scene, OrbitCamera orbit);
// The settings file's key for a model's bookmarks: its absolute path ("sphere", "figure5" as they are).
std::string bookmarkKey(const std::string& model);
// Looks through camera `index` of the model shown (-1: the orbit camera); says so in the panel.
void selectCamera(ViewerSession& s, int index);

}  // namespace diffenv
