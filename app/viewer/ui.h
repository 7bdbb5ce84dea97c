// ui.h — the Dear ImGui panel: shading and display controls, files, statistics, messages.
#pragma once
#include "app/cli/settings.h"
#include "app/viewer/state.h"

namespace diffenv {

// Draws the panel (between ImGui::NewFrame and ImGui::Render); edits `s` in place.
UiRequests drawPanel(ViewerSettings& s, const ViewerStatus& status, UiText& text);

// What the panel's roughness slider and source combo do to the settings; scripted input (the
// interaction benchmark) sets them through these too. Moving the slider selects the uniform source.
void setSliderRoughness(ShadingSettings& sh, float roughness);
void setRoughnessSource(ShadingSettings& sh, RoughnessMode mode);

}  // namespace diffenv
