// figures.cpp — figure5 and figure6: geometry, defaults, labels.
#include "app/cli/figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app/cli/text_overlay.h"
#include "renderer/core/result.h"

namespace diffenv {

namespace {

// fig 6: roughness 0 .. 0.8 in equal steps, one sphere (radius 1) each, centres this far apart on x.
constexpr int kFig6Spheres = 5;
constexpr float kFig6Step = 0.2f;
constexpr float kFig6Spacing = 2.3f;

Scene makeFigure6() {
  const Scene sphere = makeSphereScene();
  Scene scene;
  scene.name = "figure6";
  for (int i = 0; i < kFig6Spheres; ++i) {
    Material m;
    m.roughnessFactor = kFig6Step * float(i);
    scene.materials.push_back(m);
    Primitive p = sphere.primitives[0];
    const glm::vec3 offset(kFig6Spacing * float(i - kFig6Spheres / 2), 0.0f, 0.0f);
    for (Vertex& v : p.vertices) v.position += offset;
    p.material = i;
    scene.primitives.push_back(std::move(p));
  }
  updateBounds(scene);
  return scene;
}

}  // namespace

const std::vector<std::string>& namedSceneNames() {
  static const std::vector<std::string> names{"figure5", "figure6"};
  return names;
}

bool isNamedScene(const std::string& name) {
  const auto& n = namedSceneNames();
  return std::find(n.begin(), n.end(), name) != n.end();
}

Scene makeNamedScene(const std::string& name) {
  if (name == "figure5") {
    Scene s = makeSphereScene();
    s.name = "figure5";
    return s;
  }
  if (name == "figure6") return makeFigure6();
  throw InputError{name + ": not a named scene (figure5, figure6)"};
}

void applyNamedSceneDefaults(SceneOptions& o, const std::function<bool(const std::string&)>& given) {
  if (!isNamedScene(o.values.model)) return;
  const bool roughnessGiven = given("--roughness") || given("--checker");
  auto set = [&](const char* flag, auto& field, auto value, bool forViewer) {
    if (given(flag)) return;
    field = value;
    if (forViewer) o.implied.insert(flag);
  };
  // The paper rendered both figures in one real HDRI (its fig 4): the shipped courtyard.
  set("--env", o.values.env, std::string("courtyard"), true);
  // Headless renders are one frame: enough samples for the blurred parts to be smooth (the viewer
  // accumulates frames instead and keeps its own sample count).
  ShadingSettings& sh = o.values.shading;
  set("--samples", sh.samples, uint32_t(512), false);
  if (o.values.model == "figure5") {
    if (!roughnessGiven) {
      sh.checkerA = 0.0f;  // mirror squares and blurred squares
      sh.checkerB = 0.55f;
      sh.roughnessMode = RoughnessMode::Checker;
      o.implied.insert("--checker");
      o.roughnessSource = RoughnessMode::Checker;
    }
    set("--checker-scale", sh.checkerScale, 8.0f, true);
    set("--camera", o.camera, std::string("30,18,3.55"), true);
  } else {  // figure6
    if (!roughnessGiven) o.roughnessSource = RoughnessMode::Material;
    if (!given("--size")) o.values.windowWidth = 1000, o.values.windowHeight = 260;
    set("--camera", o.camera, std::string("0,0,0"), true);  // from the front; distance: fit the row
    o.fovYDeg = 10.0;                                       // a long lens: the outer spheres stay round
    o.targetOffsetY = -0.38;                                // the row in the upper part, room for the labels below
    const float half = kFig6Spacing * float(kFig6Spheres / 2) + 1.0f;
    o.fitExtent = glm::dvec2(half + 0.35, 1.52);
  }
}

std::vector<FigureLabel> figureLabels(const SceneOptions& o) {
  std::vector<FigureLabel> out;
  if (o.values.model != "figure6" || o.values.shading.roughnessMode != RoughnessMode::Material) return out;
  const Scene scene = makeNamedScene(o.values.model);
  for (const Primitive& p : scene.primitives) {
    char text[32];
    std::snprintf(text, sizeof(text), "t = %.1f", double(scene.materials[p.material].roughnessFactor));
    glm::vec3 c = p.bounds.center();
    out.push_back({text, glm::vec3(c.x, p.bounds.min.y - 0.1f, c.z)});
  }
  return out;
}

bool projectToPixel(const CameraMatrices& m, glm::vec3 world, int width, int height, glm::dvec2& pixel) {
  glm::dvec4 clip = glm::dmat4(m.viewProj) * glm::dvec4(glm::dvec3(world), 1.0);
  if (!(clip.w > 1e-9)) return false;
  pixel = glm::dvec2((clip.x / clip.w * 0.5 + 0.5) * width, (clip.y / clip.w * 0.5 + 0.5) * height);
  return std::isfinite(pixel.x) && std::isfinite(pixel.y);
}

void drawFigureLabels(const SceneOptions& o, const CameraMatrices& camera, ImageRGBA& image,
                      const DisplaySettings& display) {
  TextStyle style;
  style.pixelSize = std::max(13, int(std::lround(image.height / 10.0)));  // 13 px: the smallest readable
  for (const FigureLabel& l : figureLabels(o)) {
    glm::dvec2 px;
    if (!projectToPixel(camera, l.anchor, image.width, image.height, px)) continue;
    int y = std::min(int(std::lround(px.y)), image.height - textHeight(style.pixelSize) - 2);
    drawText(image, display, l.text, int(std::lround(px.x)), y, TextAlign::Center, style);
  }
}

SceneOptions sceneOptionsFor(const SceneOptions& o, const std::string& scene) {
  if (scene == o.values.model) return o;
  SceneOptions r = o;
  r.values.model = scene;
  r.fovYDeg = 0.0;
  r.targetOffsetY = 0.0;
  r.fitExtent = glm::dvec2(0.0);
  r.roughnessSource.reset();
  if (o.implied.count("--camera")) r.camera.clear();
  r.implied.clear();
  const bool userCamera = !r.camera.empty();
  applyNamedSceneDefaults(r, [&](const std::string& flag) { return flag == "--camera" ? userCamera : true; });
  return r;
}

double fitDistance(const SceneOptions& o, const OrbitCamera& cam, double aspect) {
  if (!(o.fitExtent.x > 0.0 || o.fitExtent.y > 0.0)) return 0.0;
  const double t = std::tan(glm::radians(std::clamp(cam.fovYDeg, 1.0, 170.0)) * 0.5);
  aspect = std::isfinite(aspect) && aspect > 1e-3 ? aspect : 1.0;
  const double d = std::max(o.fitExtent.x / (t * aspect), o.fitExtent.y / t);
  return d / (cam.radius > 0.0 ? cam.radius : 1.0);
}

}  // namespace diffenv
