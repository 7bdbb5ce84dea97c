// make_test_gltf.cpp — writes tests/data's glTF assets (TEXCOORD_1, spec-gloss, Draco, meshopt) and their broken twins.
// Usage: make_test_gltf DATA_DIR (tests/data): DATA_DIR/gltf/*.glb and DATA_DIR/bad/gltf/*.glb. The files
// are committed; rerun this after changing test_assets.h (Draco's encoder output may differ by version).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/gltf/test_assets.h"

namespace {

using namespace diffenv::testassets;

std::string gDir;

void write(const std::string& name, const Bytes& bytes) {
  std::filesystem::create_directories(std::filesystem::path(gDir + "/" + name).parent_path());
  std::ofstream f(gDir + "/" + name, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  std::printf("%s: %zu bytes\n", name.c_str(), bytes.size());
}

// An n x n image of `channels`, texel (i, j) = f(i, j, channel).
template <class F>
std::string png(int n, int channels, F f) {
  std::vector<uint8_t> t;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < channels; ++c) t.push_back(uint8_t(f(i, j, c)));
  return "data:image/png;base64," + base64(pngBytes(gDir + "/.scratch.png", n, n, channels, t));
}

// Stripes of roughness (G) along u: 0.1 .. 0.9.
std::string roughnessStripes() {
  return png(8, 3, [](int i, int, int c) { return c == 1 ? 25 + 200 * (i % 4) / 3 : 0; });
}

// Gentle bumps: the normal tilted +-0.3 along x and y in a checker.
std::string bumps() {
  return png(8, 3, [](int i, int j, int c) {
    const int s = ((i / 2 + j / 2) % 2) ? 1 : -1;
    return c == 2 ? 245 : 128 + s * (c == 0 ? 38 : -38);
  });
}

std::string colours() {
  return png(4, 3, [](int i, int j, int c) { return c == 0 ? 60 * i + 50 : c == 1 ? 60 * j + 50 : 200; });
}

// TEXCOORD_1 on the roughness texture and (KHR_texture_transform's override, scaled) the normal map; the
// base colour on TEXCOORD_0.
Gltf texcoord1(const Mesh& m) {
  Gltf g = plainGltf(m, true, json::object());
  g.doc["images"] = {{{"uri", roughnessStripes()}}, {{"uri", bumps()}}, {{"uri", colours()}}};
  g.doc["textures"] = {{{"source", 0}}, {{"source", 1}}, {{"source", 2}}};
  g.doc["materials"][0] = {
      {"pbrMetallicRoughness",
       {{"roughnessFactor", 1.0},
        {"metallicRoughnessTexture", {{"index", 0}, {"texCoord", 1}}},
        {"baseColorTexture", {{"index", 2}}}}},
      {"normalTexture",
       {{"index", 1}, {"extensions", {{"KHR_texture_transform", {{"texCoord", 1}, {"scale", {0.5, 1.0}}}}}}}}};
  g.doc["extensionsUsed"] = {"KHR_texture_transform"};
  return g;
}

// KHR_materials_pbrSpecularGlossiness: glossiness stripes in A (RGB: the specular colour, unused), the
// diffuse texture; a pbrMetallicRoughness block for viewers without the extension (roughness 0: a mirror).
Gltf specgloss(const Mesh& m) {
  Gltf g = plainGltf(m, false, json::object());
  g.doc["images"] = {{{"uri", png(8, 4, [](int i, int, int c) { return c == 3 ? 255 - 70 * (i % 4) : 180; })}},
                     {{"uri", colours()}}};
  g.doc["textures"] = {{{"source", 0}}, {{"source", 1}}};
  json sg = {{"diffuseFactor", {1.0, 0.9, 0.8, 1.0}},
             {"diffuseTexture", {{"index", 1}}},
             {"specularFactor", {0.5, 0.5, 0.5}},
             {"glossinessFactor", 0.9},
             {"specularGlossinessTexture", {{"index", 0}}}};
  g.doc["materials"][0] = {{"pbrMetallicRoughness", {{"roughnessFactor", 0.0}}},
                           {"extensions", {{"KHR_materials_pbrSpecularGlossiness", sg}}}};
  g.doc["extensionsUsed"] = {"KHR_materials_pbrSpecularGlossiness"};
  return g;
}

json stripedMaterial(Gltf& g) {
  g.doc["images"] = {{{"uri", roughnessStripes()}}};
  g.doc["textures"] = {{{"source", 0}}};
  return {{"pbrMetallicRoughness",
           {{"roughnessFactor", 0.8}, {"metallicRoughnessTexture", {{"index", 0}, {"texCoord", 1}}}}}};
}

template <class Make>
Gltf striped(const Mesh& m, Make make) {
  Gltf g = make(m, true, json::object());
  g.doc["materials"][0] = stripedMaterial(g);
  return g;
}

// The striped sphere and three cameras: 0 "front" (z = 3.5, looking down -Z), 1 "high left" (the orbit
// camera yaw 60, pitch 30 at 3.2 from the centre: `--camera 60,30,3.2` on this unit sphere), 2 "top" (orthographic,
// looking straight down).
Gltf cameras(const Mesh& m) {
  Gltf g = striped(m, plainGltf);
  const double pi = 3.14159265358979323846, yaw = 60.0 * pi / 180.0, pitch = 30.0 * pi / 180.0, d = 3.2;
  // The orbit's camera-to-world rotation Ry(yaw) Rx(-pitch) as a quaternion (x, y, z, w), and its eye.
  const double cy = std::cos(yaw / 2), sy = std::sin(yaw / 2), cx = std::cos(-pitch / 2), sx = std::sin(-pitch / 2);
  const json q1 = {cy * sx, cx * sy, -sy * sx, cy * cx};
  const json t1 = {d * std::cos(pitch) * std::sin(yaw), d * std::sin(pitch), d * std::cos(pitch) * std::cos(yaw)};
  const double h = std::sqrt(0.5);
  g.doc["nodes"].push_back({{"name", "front node"}, {"camera", 0}, {"translation", {0.0, 0.0, 3.5}}});
  g.doc["nodes"].push_back({{"camera", 1}, {"translation", t1}, {"rotation", q1}});
  g.doc["nodes"].push_back({{"camera", 2}, {"translation", {0.0, 4.0, 0.0}}, {"rotation", {-h, 0.0, 0.0, h}}});
  g.doc["scenes"][0]["nodes"] = {0, 1, 2, 3};
  g.doc["cameras"] = {
      {{"type", "perspective"}, {"name", "front"}, {"perspective", {{"yfov", 0.6}, {"znear", 0.1}}}},
      {{"type", "perspective"}, {"name", "high left"}, {"perspective", {{"yfov", 40.0 * pi / 180.0}, {"znear", 0.1}}}},
      {{"type", "orthographic"},
       {"name", "top"},
       {"orthographic", {{"xmag", 1.3}, {"ymag", 1.3}, {"znear", 0.1}, {"zfar", 10.0}}}}};
  return g;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_test_gltf DATA_DIR\n");
    return 2;
  }
  gDir = argv[1];
  const Mesh m = sphere(24, 12);
  write("gltf/texcoord1.glb", texcoord1(m).glb());
  write("gltf/specgloss.glb", specgloss(m).glb());
  const Gltf plain = striped(m, plainGltf), draco = striped(m, dracoGltf), meshopt = striped(m, meshoptGltf);
  write("gltf/sphere.glb", plain.glb());
  write("gltf/draco.glb", draco.glb());
  write("gltf/meshopt.glb", meshopt.glb());
  write("gltf/cameras.glb", cameras(m).glb());

  // The broken twins: one lie each, the file otherwise consistent.
  Gltf g = draco;
  g.doc["bufferViews"][0]["byteLength"] = draco.bin.size() * 2 / 3;
  write("bad/gltf/draco-truncated.glb", g.glb());
  g = draco;
  g.doc["accessors"][0]["count"] = int(draco.doc["accessors"][0]["count"]) + 7;
  write("bad/gltf/draco-lying-count.glb", g.glb());
  g = meshopt;
  json& ext = g.doc["bufferViews"][0]["extensions"]["EXT_meshopt_compression"];
  ext["byteLength"] = int(ext["byteLength"]) / 2;
  write("bad/gltf/meshopt-truncated.glb", g.glb());
  g = meshopt;
  json& uv = g.doc["bufferViews"][2];
  uv["extensions"]["EXT_meshopt_compression"]["count"] = int(uv["extensions"]["EXT_meshopt_compression"]["count"]) * 4;
  uv["byteLength"] = int(uv["extensions"]["EXT_meshopt_compression"]["count"]) * 8;
  write("bad/gltf/meshopt-lying-count.glb", g.glb());
  g = texcoord1(m);
  g.doc["accessors"][3]["count"] = int(g.doc["accessors"][3]["count"]) - 1;
  write("bad/gltf/texcoord1-count.glb", g.glb());
  g = specgloss(m);
  g.doc["materials"][0]["extensions"]["KHR_materials_pbrSpecularGlossiness"]["specularGlossinessTexture"]["index"] = 5;
  write("bad/gltf/specgloss-texture.glb", g.glb());
  g = cameras(m);
  g.doc["nodes"][2]["camera"] = 3;
  write("bad/gltf/camera-index.glb", g.glb());
  return 0;
}
