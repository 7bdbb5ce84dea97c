// figures.h — the paper's figures as named scenes (`--scene figure5`, `--scene figure6`), with their own defaults.
//
// figure5: the built-in sphere with a checker of two roughness values (t = 0, a mirror, and t = 0.55) in
//          the shipped courtyard HDRI, like the paper's fig 5.
// figure6: five spheres in a row, t = 0, 0.2, 0.4, 0.6, 0.8 (one material each), seen from the front in a
//          wide frame, labelled "t = 0.0" ... under each sphere in PNG output, like fig 6.
// A named scene fills in the scene flags the user did not give; the flags given always win.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "app/cli/scene_options.h"
#include "renderer/io/image_io.h"

namespace diffenv {

bool isNamedScene(const std::string& name);
const std::vector<std::string>& namedSceneNames();  // figure5, figure6
// The geometry and materials; throws InputError for a name that is not a named scene.
Scene makeNamedScene(const std::string& name);

// Sets what the named scene o.values.model decides (environment, size, roughness source, checker, camera, samples)
// unless given(flag) says the flag was on the command line; records in o.implied the flags a viewer
// should take from it. Does nothing for other scenes.
void applyNamedSceneDefaults(SceneOptions& o, const std::function<bool(const std::string&)>& given);

// A label under an object of a named scene: `anchor` is the world point at its top centre.
struct FigureLabel {
  std::string text;
  glm::vec3 anchor;
};
// figure6's "t = 0.0" ... labels when the spheres show their own roughness (the material's); else none.
std::vector<FigureLabel> figureLabels(const SceneOptions& o);

// World point to pixel (x right, y down) through the matrices; false behind the camera.
bool projectToPixel(const CameraMatrices& m, glm::vec3 world, int width, int height, glm::dvec2& pixel);

// Draws figureLabels(o) into a linear image seen through `camera` (for PNG output: the labels are blended
// in display space, see app/cli/text_overlay.h). Text size follows the image height.
void drawFigureLabels(const SceneOptions& o, const CameraMatrices& camera, ImageRGBA& image,
                      const DisplaySettings& display);

// The options for showing `scene` instead of o.values.model (a model opened in the viewer): o's camera extras
// (lens, aim, fit) only for the scene they were made for, a named scene's own camera for a named scene.
SceneOptions sceneOptionsFor(const SceneOptions& o, const std::string& scene);

// The distance (bounding radii) at which the named scene's fit extent fills a view of `aspect`; 0 if it has none.
double fitDistance(const SceneOptions& o, const OrbitCamera& cam, double aspect);

}  // namespace diffenv
