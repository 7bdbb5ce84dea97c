// player.h — `diffenv --demo` in the viewer: the timeline drives camera, shading and environment each
// frame through the viewer's driver interface (app/viewer/driver.h); any key or mouse move pauses it and
// hands the viewer back to the user, Space resumes.
#pragma once
#include <memory>
#include <string>

#include "app/demo/demo.h"
#include "app/viewer/driver.h"

namespace diffenv {

// `userEnv`: the --env value ("" if none). The timeline is read by the driver's open() (InputError: exit 2
// before any window opens); environments load later, on worker threads a few seconds before the timeline
// shows them.
std::unique_ptr<ViewerDriver> createDemoPlayer(const DemoOptions& o, const std::string& userEnv);

}  // namespace diffenv
