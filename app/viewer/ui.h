// ui.h — the Dear ImGui panel: shading and display controls, files, statistics, messages.
#pragma once
#include "app/cli/settings.h"
#include "app/viewer/state.h"

namespace diffenv {

// Draws the panel (between ImGui::NewFrame and ImGui::Render); edits `s` in place.
UiRequests drawPanel(ViewerSettings& s, const ViewerStatus& status, UiText& text);

struct Setting;

// The control of a row of the table of settings (app/cli/settings_table.h: its widget), by the row or its key;
// true when the user changed it (then set with the row's onSet, as its flag would).
bool settingWidget(ViewerSettings& s, const Setting& row);
bool settingWidget(ViewerSettings& s, const char* key);
// The controls of a section of the panel ("shading", "display", ...: the rows' widget.section), in the table's order.
bool settingWidgets(ViewerSettings& s, const char* section);

// What the panel's roughness slider and source combo do to the settings; scripted input (the
// interaction benchmark) sets them through these too. Moving the slider selects the uniform source.
void setSliderRoughness(ShadingSettings& sh, float roughness);
void setRoughnessSource(ShadingSettings& sh, RoughnessMode mode);

}  // namespace diffenv
