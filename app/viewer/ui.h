// ui.h — the Dear ImGui panel: shading and display controls, files, statistics, messages.
#pragma once
#include "app/viewer/settings.h"
#include "app/viewer/state.h"

namespace diffenv {

// Draws the panel (between ImGui::NewFrame and ImGui::Render); edits `s` in place.
UiRequests drawPanel(ViewerSettings& s, const ViewerStatus& status, UiText& text);

}  // namespace diffenv
