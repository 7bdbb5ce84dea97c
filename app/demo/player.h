// player.h — `diffenv --demo` in the viewer: the timeline drives camera, shading and environment each
// frame; any key or mouse move pauses it and hands the viewer back to the user, Space resumes.
#pragma once
#include <memory>

namespace diffenv {

struct DemoPlayer;
struct ViewerOptions;
struct ViewerSession;
struct WindowInput;

// Reads the timeline (InputError: exit 2 before any window opens). Environments load later, on worker
// threads a few seconds before the timeline shows them.
std::shared_ptr<DemoPlayer> createDemoPlayer(const ViewerOptions& o);

// Once per frame, after the viewer has applied the user's input: pause/resume, then (playing) the
// timeline's camera yaw, shading and environment at the demo's clock.
void updateDemo(ViewerSession& s, const WindowInput& in, double now);

// Between ImGui::NewFrame and ImGui::Render: the demo's captions (when playing or paused) and the
// figure labels of a named scene (figure6's "t = 0.0" ...), with ImGui at a large font size.
void drawViewerOverlays(ViewerSession& s);

bool demoPaused(const DemoPlayer& d);

}  // namespace diffenv
