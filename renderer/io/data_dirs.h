// data_dirs.h — where diffenv finds what it ships: HDRIs, the demo timeline, shaders, fonts, the bench's plotter.
//
// Search order (README, "Install"): beside the executable (PREFIX/share/diffenv for PREFIX/bin/diffenv),
// $XDG_DATA_HOME/diffenv (default ~/.local/share/diffenv), each of $XDG_DATA_DIRS/diffenv (default
// /usr/local/share:/usr/share), $DIFFENV_ASSET_DIR, and last the source tree the binary was built from
// (its assets/ folder, while it exists). A binary still in its build folder puts the source tree first,
// so a developer's build never picks up an older installed copy; an installed binary never reads its
// source tree. Roots hold hdri/, demo/, fonts/,
// gltf/; an installed root also holds shaders/ and bench/plot.py, which in the source tree are shaders/
// and app/bench/plot.py (shaderSourceDir, benchPlotScript).
#pragma once
#include <string>
#include <vector>

namespace diffenv {

// The data roots that exist, in search order.
std::vector<std::string> dataRoots();

// The first root's `relative` (a file or folder) that exists; "" when none has it.
std::string findData(const std::string& relative);

// The folder of the running executable ("" if /proc/self/exe cannot be read).
std::string executableDir();

// The GLSL sources for hot reload: an installed root's shaders/, or the source tree's; "" when none.
std::string shaderSourceDir();

// The bench's plotting script: an installed root's bench/plot.py, or the source tree's app/bench/plot.py.
std::string benchPlotScript();

}  // namespace diffenv
