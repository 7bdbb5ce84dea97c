// scenes.cpp — the bench's scenes, built in code: checker sphere, the paper's fig 6 row, a textured glTF.
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "app/bench/bench.h"
#include "app/cli/scene_options.h"
#include "renderer/core/result.h"
#include "renderer/core/strings.h"
#include "renderer/io/gltf_loader.h"

namespace diffenv {

BenchScene makeCheckerSphereScene() {
  BenchScene b;
  b.name = "sphere-checker";
  b.description = "the built-in sphere, checker of t = 0 / 0.5, 8 squares per UV unit (fig 5)";
  b.signature = "sphere 128x64";
  b.scene = makeSphereScene();
  b.shading.roughnessMode = RoughnessMode::Checker;
  b.shading.checkerA = 0.0f;
  b.shading.checkerB = 0.5f;
  b.shading.checkerScale = 8.0f;
  b.camera = defaultCamera(b.scene);
  return b;
}

BenchScene makeFig6Scene() {
  BenchScene b;
  b.name = "fig6";
  b.description = "a row of five spheres, t = 0, 0.2, 0.4, 0.6, 0.8 (the paper's fig 6), from the front";
  b.signature = "fig6 5 spheres 128x64 spacing 2.2";
  const Scene sphere = makeSphereScene();
  b.scene.name = "fig6";
  const float spacing = 2.2f;
  for (int i = 0; i < 5; ++i) {
    Material m;
    m.roughnessFactor = 0.2f * float(i);
    b.scene.materials.push_back(m);
    Primitive p = sphere.primitives[0];
    glm::vec3 offset(spacing * float(i - 2), 0.0f, 0.0f);
    for (Vertex& v : p.vertices) v.position += offset;
    p.material = i;
    b.scene.primitives.push_back(std::move(p));
  }
  updateBounds(b.scene);
  b.shading.roughnessMode = RoughnessMode::Material;
  b.camera = defaultCamera(b.scene);
  b.camera.yawDeg = 0.0;
  b.camera.pitchDeg = 0.0;
  b.camera.distance = 1.6;  // bounding radii: the row fills the width of a 16:9 frame
  return b;
}

BenchScene makeTexturedScene(const std::string& path) {
  BenchScene b;
  b.name = "textured";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError{"--model: " + path + ": no such file"};
  const std::string ext = lowerExtension(path);
  if (ext != ".gltf" && ext != ".glb") throw InputError{"--model: " + path + ": not a .gltf or .glb file"};
  Result<Scene> r = loadGltf(path);
  if (!r) throw InputError{"--model: " + r.error()};
  for (const std::string& w : r->warnings) std::fprintf(stderr, "diffenv: warning: %s\n", w.c_str());
  b.scene = r.take();
  bool textured = false;
  for (const Primitive& p : b.scene.primitives)
    if (p.material >= 0 && p.material < int(b.scene.materials.size()) &&
        b.scene.materials[p.material].roughnessTexture >= 0)
      textured = true;
  if (!textured)
    throw InputError{"--model: " + path + " has no metallicRoughness texture (the bench's textured scene needs one)"};
  size_t triangles = 0;
  for (const Primitive& p : b.scene.primitives) triangles += p.indices.size() / 3;
  std::ostringstream d;
  d << std::filesystem::path(path).filename().string() << ", " << triangles
    << " triangles, roughness = factor x texture";
  b.description = d.str();
  auto size = std::filesystem::file_size(path, ec);
  auto mtime = std::filesystem::last_write_time(path, ec).time_since_epoch().count();
  std::ostringstream sig;
  sig << "gltf " << std::filesystem::absolute(path).string() << " " << size << " " << mtime << " " << triangles;
  b.signature = sig.str();
  b.shading.roughnessMode = RoughnessMode::Material;
  b.camera = defaultCamera(b.scene);
  return b;
}

}  // namespace diffenv
