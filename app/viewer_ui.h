// viewer_ui.h — the Dear ImGui panel: shading and display controls, files, statistics, messages.
#pragma once
#include "app/viewer_settings.h"
#include "app/viewer_state.h"

namespace diffenv {

// Draws the panel (between ImGui::NewFrame and ImGui::Render); edits `s` in place.
UiRequests drawPanel(ViewerSettings& s, const ViewerStatus& status, UiText& text);

}  // namespace diffenv
