// gltf_loader_test.cpp — loadGltf on good, bad and generated glTF files: facts, confinement, bounds, repairs, fuzz.
#include "renderer/io/gltf_loader.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "renderer/io/gltf_compression.h"
#include "renderer/io/gltf_validate.h"
#include "tests/gltf/test_assets.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Bytes = std::vector<unsigned char>;
using testassets::append;
using testassets::base64;
using testassets::makeGlb;
using testassets::readBytes;

const std::string kGood = DIFFENV_ASSET_DIR "/gltf/";         // the Khronos sample models that ship
const std::string kBad = DIFFENV_TEST_DATA_DIR "/bad/gltf/";  // crafted broken files (tests/data)

// ---------------------------------------------------------------- helpers

// A fresh folder under the system temp dir, removed with everything in it.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("diffenv-gltf-" + std::to_string(::getpid()) + "-" +
                                         std::to_string(counter++) + "-" + std::to_string(rd()));
    fs::create_directories(path_);
    path_ = fs::canonical(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void writeBytes(const std::string& path, const Bytes& bytes) {
  fs::create_directories(fs::path(path).parent_path());
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void writeText(const std::string& path, const std::string& text) { writeBytes(path, Bytes(text.begin(), text.end())); }

// A quad (two triangles, z = 0, counter-clockwise seen from +z): 4 positions, 4 uvs, 6 ushort indices.
Bytes quadBin() {
  Bytes b;
  append(b, std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});  // 0..47
  append(b, std::vector<float>{0, 0, 1, 0, 1, 1, 0, 1});              // 48..79
  append(b, std::vector<uint16_t>{0, 1, 2, 0, 2, 3});                 // 80..91
  return b;
}

// The glTF for quadBin() stored at `uri` (or in a data: URI when uri is empty).
json quadGltf(const std::string& uri = "") {
  json j = R"({
    "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
    "materials": [{"pbrMetallicRoughness": {"roughnessFactor": 0.5}}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 32},
                    {"buffer": 0, "byteOffset": 80, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3"},
                  {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
                  {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}]
  })"_json;
  Bytes bin = quadBin();
  j["buffers"] = json::array({{{"byteLength", bin.size()},
                               {"uri", uri.empty() ? "data:application/octet-stream;base64," + base64(bin) : uri}}});
  return j;
}

size_t triangleCount(const Scene& s) {
  size_t n = 0;
  for (const Primitive& p : s.primitives) n += p.indices.size() / 3;
  return n;
}

// Everything a renderer relies on: finite data, unit normals, valid indices, bounds.
void expectSane(const Scene& s) {
  for (const Primitive& p : s.primitives) {
    ASSERT_EQ(p.indices.size() % 3, 0u);
    ASSERT_FALSE(p.indices.empty());
    for (uint32_t i : p.indices) ASSERT_LT(i, p.vertices.size());
    for (const Vertex& v : p.vertices) {
      for (int k = 0; k < 3; ++k) ASSERT_TRUE(std::isfinite(v.position[k]) && std::isfinite(v.normal[k]));
      ASSERT_TRUE(std::isfinite(v.uv.x) && std::isfinite(v.uv.y));
      ASSERT_NEAR(glm::length(v.normal), 1.0f, 1e-3f);
    }
    ASSERT_TRUE(p.material >= -1 && p.material < int(s.materials.size()));
  }
  for (const Material& m : s.materials)
    ASSERT_TRUE(m.roughnessTexture >= -1 && m.roughnessTexture < int(s.textures.size()));
  for (const Texture& t : s.textures)
    ASSERT_EQ(t.texels.size(), size_t(t.width) * size_t(t.height) * size_t(t.channels));
  if (!s.primitives.empty()) { ASSERT_FALSE(s.bounds.empty()); }
}

// A failure names the file first and fits on one line.
void expectFailure(const Result<Scene>& r, const std::string& path, const std::string& mentions = "") {
  ASSERT_FALSE(r) << path << " loaded";
  EXPECT_EQ(r.error().rfind(path + ": ", 0), 0u) << r.error();
  EXPECT_GT(r.error().size(), path.size() + 2) << r.error();
  EXPECT_EQ(r.error().find('\n'), std::string::npos) << r.error();
  if (!mentions.empty()) { EXPECT_NE(r.error().find(mentions), std::string::npos) << r.error(); }
}

void expectConfined(const std::vector<std::string>& opened, const std::string& modelPath) {
  std::string folder = fs::canonical(fs::path(modelPath).parent_path()).string() + "/";
  for (const std::string& p : opened) {
    std::string real = fs::weakly_canonical(p).string();
    EXPECT_EQ(real.rfind(folder, 0), 0u) << p << " is outside " << folder;
  }
}

// Loads and checks: a clean success with sane data, or a one-line failure naming the file; confined either way.
bool loadsCleanlyOrFails(const std::string& path, const GltfLimits& limits = {}) {
  std::vector<std::string> opened;
  Result<Scene> r = loadGltf(path, limits, &opened);
  expectConfined(opened, path);
  if (r) {
    expectSane(*r);
  } else {
    expectFailure(r, path);
  }
  return bool(r);
}

// Triangle data for a one-node glTF; empty arrays are left out (idx empty: not indexed).
struct MeshData {
  std::vector<float> pos, nrm, uv;
  std::vector<uint32_t> idx;
  int mode = 4;
  std::vector<float> tan;  // TANGENT (4 per vertex), left out when empty
};

MeshData quadData() { return {{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, {}, {0, 0, 1, 0, 1, 1, 0, 1}, {0, 1, 2, 0, 2, 3}}; }

// The glTF of `d`, with its arrays tightly packed in one data: URI buffer (accessor order: POSITION, NORMAL,
// TEXCOORD_0, indices, as present).
json meshGltf(const MeshData& d) {
  json j = R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
               "bufferViews": [], "accessors": []})"_json;
  json prim = {{"attributes", json::object()}, {"mode", d.mode}};
  Bytes bin;
  auto add = [&](const Bytes& data, int componentType, const char* type, size_t count) {
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", data.size()}});
    j["accessors"].push_back({{"bufferView", j["bufferViews"].size() - 1},
                              {"componentType", componentType},
                              {"count", count},
                              {"type", type}});
    bin.insert(bin.end(), data.begin(), data.end());
    return j["accessors"].size() - 1;
  };
  auto floats = [](const std::vector<float>& v) {
    Bytes b;
    append(b, v);
    return b;
  };
  prim["attributes"]["POSITION"] = add(floats(d.pos), 5126, "VEC3", d.pos.size() / 3);
  if (!d.nrm.empty()) prim["attributes"]["NORMAL"] = add(floats(d.nrm), 5126, "VEC3", d.nrm.size() / 3);
  if (!d.uv.empty()) prim["attributes"]["TEXCOORD_0"] = add(floats(d.uv), 5126, "VEC2", d.uv.size() / 2);
  if (!d.tan.empty()) prim["attributes"]["TANGENT"] = add(floats(d.tan), 5126, "VEC4", d.tan.size() / 4);
  if (!d.idx.empty()) {
    Bytes b;
    append(b, d.idx);
    prim["indices"] = add(b, 5125, "SCALAR", d.idx.size());
  }
  j["meshes"] = json::array({{{"primitives", json::array({prim})}}});
  j["buffers"] =
      json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
  return j;
}

std::string save(const TempDir& d, const json& j, const std::string& name = "model.gltf") {
  writeText(d / name, j.dump());
  return d / name;
}

// Loads `j` saved in `d`; checks confinement whatever the outcome.
Result<Scene> loadJson(const TempDir& d, const json& j, const GltfLimits& limits = {},
                       const std::string& name = "model.gltf", const SceneContent& content = {}) {
  std::string path = save(d, j, name);
  std::vector<std::string> opened;
  Result<Scene> r = loadGltf(path, limits, &opened, content);
  expectConfined(opened, path);
  return r;
}

void expectJsonFails(const json& j, const std::string& mentions, const GltfLimits& limits = {}) {
  TempDir d;
  Result<Scene> r = loadJson(d, j, limits);
  expectFailure(r, d / "model.gltf", mentions);
}

bool hasWarning(const Scene& s, const std::string& text) {
  for (const std::string& w : s.warnings)
    if (w.find(text) != std::string::npos) return true;
  return false;
}

// ---------------------------------------------------------------- the shared good models

struct GoodModel {
  const char* path;
  size_t minTriangles;
};

TEST(GltfLoader, GoodModelsLoadSane) {
  const GoodModel models[] = {
      {"Box/glTF/Box.gltf", 12},
      {"Box/glTF-Binary/Box.glb", 12},
      {"BoxTextured/glTF-Binary/BoxTextured.glb", 12},
      {"Cube/glTF/Cube.gltf", 12},
      {"Suzanne/glTF/Suzanne.gltf", 500},
      {"TwoSidedPlane/glTF/TwoSidedPlane.gltf", 2},
      {"SimpleMeshes/glTF/SimpleMeshes.gltf", 2},
      {"DataUriTriangle/DataUriTriangle.gltf", 1},
  };
  for (const GoodModel& m : models) {
    SCOPED_TRACE(m.path);
    std::string path = kGood + m.path;
    std::vector<std::string> opened;
    Result<Scene> r = loadGltf(path, {}, &opened);
    ASSERT_TRUE(r) << r.error();
    EXPECT_GE(triangleCount(*r), m.minTriangles);
    expectSane(*r);
    EXPECT_FALSE(r->bounds.empty());
    EXPECT_EQ(r->name, fs::path(path).filename().string());
    ASSERT_FALSE(opened.empty());
    EXPECT_EQ(opened[0], fs::canonical(path).string());
    expectConfined(opened, path);
  }
}

TEST(GltfLoader, BoxFacts) {
  for (const char* p : {"Box/glTF/Box.gltf", "Box/glTF-Binary/Box.glb"}) {
    Result<Scene> r = loadGltf(kGood + p);
    ASSERT_TRUE(r) << r.error();
    EXPECT_EQ(triangleCount(*r), 12u);
    EXPECT_EQ(r->primitives.size(), 1u);
    EXPECT_TRUE(r->warnings.empty()) << r->warnings[0];
    EXPECT_NEAR(r->bounds.min.x, -0.5f, 1e-5f);
    EXPECT_NEAR(r->bounds.max.y, 0.5f, 1e-5f);
    EXPECT_NEAR(r->bounds.radius(), std::sqrt(3.0f) / 2, 1e-4f);
    ASSERT_EQ(r->materials.size(), 1u);
    EXPECT_EQ(r->materials[0].roughnessTexture, -1);
  }
}

TEST(GltfLoader, SimpleMeshesInstancesOneMeshTwice) {
  Result<Scene> r = loadGltf(kGood + "SimpleMeshes/glTF/SimpleMeshes.gltf");
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r->primitives.size(), 2u);
  EXPECT_EQ(triangleCount(*r), 2u);
  EXPECT_NE(r->primitives[0].bounds.min.x, r->primitives[1].bounds.min.x);  // the second node is translated
  EXPECT_NEAR(r->primitives[1].bounds.min.x - r->primitives[0].bounds.min.x, 1.0f, 1e-5f);
  EXPECT_TRUE(r->warnings.empty()) << r->warnings[0];
}

// The G channel of an image file, read by path (the reference for the loader's in-memory decode).
std::vector<unsigned char> greenOf(const std::string& path, int* w, int* h) {
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << OIIO::geterror();
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  *w = spec.width, *h = spec.height;
  std::vector<unsigned char> g(size_t(spec.width) * spec.height);
  int ch = spec.nchannels >= 3 ? 1 : 0;
  EXPECT_TRUE(in->read_image(0, 0, ch, ch + 1, OIIO::TypeDesc::UINT8, g.data()));
  return g;
}

TEST(GltfLoader, RoughnessTexturesAreTheGreenChannel) {
  struct Case {
    const char* gltf;
    const char* image;
    int size;
  };
  for (const Case& c :
       {Case{"Suzanne/glTF/Suzanne.gltf", "Suzanne/glTF/Suzanne_MetallicRoughness.png", 256},
        Case{"Cube/glTF/Cube.gltf", "Cube/glTF/Cube_MetallicRoughness.png", 512},
        Case{"TwoSidedPlane/glTF/TwoSidedPlane.gltf", "TwoSidedPlane/glTF/TwoSidedPlane_MetallicRoughness.png", 256}}) {
    SCOPED_TRACE(c.gltf);
    std::vector<std::string> opened;
    Result<Scene> r = loadGltf(kGood + c.gltf, {}, &opened, SceneContent{false, false});
    ASSERT_TRUE(r) << r.error();
    ASSERT_EQ(r->textures.size(), 1u);
    const Texture& t = r->textures[0];
    EXPECT_EQ(t.width, c.size);
    EXPECT_EQ(t.height, c.size);
    int w = 0, h = 0;
    EXPECT_EQ(t.texels, greenOf(kGood + c.image, &w, &h));
    bool usesTexture = false;
    for (const Primitive& p : r->primitives) {
      ASSERT_GE(p.material, 0);
      usesTexture |= r->materials[size_t(p.material)].roughnessTexture == 0;
      EXPECT_TRUE(p.hasUv);
    }
    EXPECT_TRUE(usesTexture);
    // Load only what the shading uses: without normal maps and tint, the base colour and normal maps are
    // never opened (GltfNormalMaps.OpenedOnlyWhenUsed has the other cases).
    for (const std::string& p : opened) {
      EXPECT_EQ(p.find("BaseColor"), std::string::npos) << p;
      EXPECT_EQ(p.find("_Normal"), std::string::npos) << p;
    }
  }
  Result<Scene> plane = loadGltf(kGood + "TwoSidedPlane/glTF/TwoSidedPlane.gltf");
  ASSERT_TRUE(plane);
  EXPECT_TRUE(plane->materials.at(0).doubleSided);
}

TEST(GltfLoader, BoxTexturedHasNoRoughnessTexture) {
  Result<Scene> r = loadGltf(kGood + "BoxTextured/glTF-Binary/BoxTextured.glb");
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->textures.empty());  // base colour only: not decoded
  EXPECT_TRUE(r->primitives.at(0).hasUv);
}

// ---------------------------------------------------------------- the shared bad and hard models

TEST(GltfLoader, SharedBadModelsFailWithOneLine) {
  struct Expect {
    const char* file;
    const char* mentions;
  };
  const Expect known[] = {{"absolute-path.gltf", "absolute"},
                          {"path-traversal.gltf", ".."},
                          {"remote-uri.gltf", "http:"},
                          {"directory-uri.gltf", "directory"},
                          {"node-cycle.gltf", "cycle"},
                          {"truncated.glb", "truncated"},
                          {"not-json.gltf", "JSON"},
                          {"missing-buffer-file.gltf", "does not exist"},
                          {"accessor-past-buffer.gltf", "accessor 0"},
                          {"accessor-count-overflow.gltf", "accessor 0"}};
  int seen = 0;
  for (const auto& entry : fs::directory_iterator(kBad)) {
    std::string ext = entry.path().extension().string();
    if (ext != ".gltf" && ext != ".glb") continue;
    std::string path = entry.path().string();
    SCOPED_TRACE(path);
    std::vector<std::string> opened;
    Result<Scene> r = loadGltf(path, {}, &opened);
    std::string mentions;
    for (const Expect& e : known)
      if (entry.path().filename() == e.file) mentions = e.mentions;
    expectFailure(r, path, mentions);
    expectConfined(opened, path);
    ++seen;
  }
  EXPECT_GE(seen, 15);
}

TEST(GltfLoader, NanTransformLoadsWithAWarning) {
  std::string path = DIFFENV_TEST_DATA_DIR "/hard/nan-transform.gltf";
  Result<Scene> r = loadGltf(path);
  ASSERT_TRUE(r) << r.error();
  expectSane(*r);
  ASSERT_FALSE(r->warnings.empty());
  EXPECT_NE(r->warnings[0].find("nan-transform.gltf: "), std::string::npos) << r->warnings[0];
  EXPECT_NE(r->warnings[0].find("degenerate"), std::string::npos) << r->warnings[0];
}

// ---------------------------------------------------------------- file names and containers

TEST(GltfFiles, ExtensionsAndMissingFiles) {
  TempDir d;
  writeText(d / "model.obj", "v 0 0 0\n");
  expectFailure(loadGltf(d / "model.obj"), d / "model.obj", "extension");
  expectFailure(loadGltf(d / "noext"), d / "noext", "extension");
  expectFailure(loadGltf(d / "missing.gltf"), d / "missing.gltf", "not found");
  fs::create_directory(d.path() / "dir.gltf");
  expectFailure(loadGltf(d / "dir.gltf"), d / "dir.gltf", "directory");
  writeText(d / "empty.gltf", "");
  expectFailure(loadGltf(d / "empty.gltf"), d / "empty.gltf", "empty");
  writeText(d / "array.gltf", "[1, 2, 3]");
  expectFailure(loadGltf(d / "array.gltf"), d / "array.gltf", "not an object");
  writeText(d / "text.glb", quadGltf().dump());
  expectFailure(loadGltf(d / "text.glb"), d / "text.glb", "magic");
  // Upper-case extensions are fine.
  fs::copy_file(kGood + "Box/glTF/Box.gltf", d / "BOX.GLTF");
  fs::copy_file(kGood + "Box/glTF/Box0.bin", d / "Box0.bin");
  Result<Scene> r = loadGltf(d / "BOX.GLTF");
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->name, "BOX.GLTF");
}

TEST(GltfFiles, RequiredExtensionsAreRefused) {
  json j = quadGltf();
  j["extensionsRequired"] = {"KHR_texture_basisu"};
  expectJsonFails(j, "KHR_texture_basisu");
}

TEST(GltfFiles, FileSizeAndBufferLimits) {
  expectFailure(loadGltf(kGood + "Box/glTF-Binary/Box.glb", GltfLimits{.maxFileBytes = 100}),
                kGood + "Box/glTF-Binary/Box.glb", "limit 100");
  expectFailure(loadGltf(kGood + "Box/glTF/Box.gltf", GltfLimits{.maxBufferBytes = 10}), kGood + "Box/glTF/Box.gltf",
                "limit 10");
  expectFailure(loadGltf(kGood + "Suzanne/glTF/Suzanne.gltf", GltfLimits{.maxTriangles = 5}),
                kGood + "Suzanne/glTF/Suzanne.gltf", "triangles");
  // An external buffer over the per-file limit is refused before it is read.
  TempDir d;
  Bytes big = quadBin();
  big.resize(4096);
  writeBytes(d / "big.bin", big);
  json j = quadGltf("big.bin");
  j["buffers"][0]["byteLength"] = big.size();
  std::vector<std::string> opened;
  std::string path = save(d, j);
  expectFailure(loadGltf(path, GltfLimits{.maxFileBytes = 3000}, &opened), path, "limit 3000");
  EXPECT_EQ(opened.size(), 1u);
}

TEST(GltfGlb, ContainerChecks) {
  Bytes good = makeGlb(quadGltf("").dump(), {});
  TempDir d;
  auto fails = [&](Bytes b, const std::string& mentions) {
    writeBytes(d / "x.glb", b);
    expectFailure(loadGltf(d / "x.glb"), d / "x.glb", mentions);
  };
  writeBytes(d / "ok.glb", good);
  ASSERT_TRUE(loadGltf(d / "ok.glb")) << loadGltf(d / "ok.glb").error();
  Bytes v1 = good;
  v1[4] = 1;
  fails(v1, "version");
  Bytes notJson = good;
  notJson[16] = 'X';
  fails(notJson, "JSON");
  // A BIN chunk whose length ignores its own 8-byte header: tinygltf 2.7 would copy 8 bytes past the file.
  Bytes bin = quadBin();
  json j = quadGltf();
  j["buffers"][0].erase("uri");
  Bytes glb = makeGlb(j.dump(), bin);
  writeBytes(d / "bin.glb", glb);
  Result<Scene> r = loadGltf(d / "bin.glb");
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(triangleCount(*r), 2u);
  size_t jsonEnd = 20 + (size_t(glb[12]) | size_t(glb[13]) << 8);
  uint32_t overrun = uint32_t(glb.size() - jsonEnd);
  std::memcpy(glb.data() + jsonEnd, &overrun, 4);
  j["buffers"][0]["byteLength"] = overrun;
  fails(glb, "BIN chunk");
  // Trailing bytes after the declared length are ignored.
  Bytes trailing = makeGlb(quadGltf().dump(), {});
  trailing.insert(trailing.end(), 16, 0xAB);
  writeBytes(d / "trailing.glb", trailing);
  EXPECT_TRUE(loadGltf(d / "trailing.glb"));
}

TEST(GltfGlb, TruncatedAtEveryLength) {
  Bytes box = readBytes(kGood + "Box/glTF-Binary/Box.glb");
  Bytes textured = readBytes(kGood + "BoxTextured/glTF-Binary/BoxTextured.glb");
  ASSERT_GT(box.size(), 1000u);
  TempDir d;
  std::string path = d / "t.glb";
  for (size_t n = 0; n < box.size(); n += n < 300 ? 1 : 5) {
    writeBytes(path, Bytes(box.begin(), box.begin() + long(n)));
    ASSERT_FALSE(loadsCleanlyOrFails(path)) << n;
  }
  for (size_t n = 0; n < textured.size(); n += n < 2000 ? 7 : 97) {
    writeBytes(path, Bytes(textured.begin(), textured.begin() + long(n)));
    ASSERT_FALSE(loadsCleanlyOrFails(path)) << n;
  }
}

TEST(GltfGlb, TruncatedGltfText) {
  TempDir d;
  fs::copy_file(kGood + "Box/glTF/Box0.bin", d / "Box0.bin");
  Bytes text = readBytes(kGood + "Box/glTF/Box.gltf");
  for (size_t n = 0; n < text.size(); n += 13) {
    writeBytes(d / "Box.gltf", Bytes(text.begin(), text.begin() + long(n)));
    loadsCleanlyOrFails(d / "Box.gltf");
  }
  Bytes bin = readBytes(kGood + "Box/glTF/Box0.bin");
  fs::copy_file(kGood + "Box/glTF/Box.gltf", d / "Box.gltf", fs::copy_options::overwrite_existing);
  for (size_t n = 0; n < bin.size(); n += 37) {
    writeBytes(d / "Box0.bin", Bytes(bin.begin(), bin.begin() + long(n)));
    expectFailure(loadGltf(d / "Box.gltf"), d / "Box.gltf");
  }
}

// ---------------------------------------------------------------- URIs

TEST(GltfUris, RefusedUnlessInsideTheModelFolder) {
  TempDir outside, d;
  writeBytes(outside / "secret.bin", quadBin());
  writeBytes(d / "quad.bin", quadBin());
  writeBytes(d / "sub/quad.bin", quadBin());
  fs::create_symlink(outside / "secret.bin", d / "link.bin");
  fs::create_directory_symlink(outside.path(), d / "linkdir");
  ASSERT_EQ(::mkfifo((d / "pipe.bin").c_str(), 0600), 0);
  std::string up = "../" + outside.path().filename().string() + "/secret.bin";
  struct Case {
    std::string uri, mentions;
  };
  const Case cases[] = {
      {outside / "secret.bin", "absolute"},
      {up, ".."},
      {"%2e%2e/" + outside.path().filename().string() + "/secret.bin", ".."},
      {"sub/../../x.bin", ".."},
      {"..\\x.bin", ".."},
      {"http://127.0.0.1:9/quad.bin", "http:"},
      {"HTTPS://example.com/quad.bin", "HTTPS:"},
      {"file:///etc/passwd", "file:"},
      {"data:application/x-unknown;base64,AAAA", "data:"},
      {".", "directory"},
      {"sub/", "directory"},
      {"sub", "directory"},
      {"link.bin", "outside"},
      {"linkdir/secret.bin", "outside"},
      {"pipe.bin", "not a regular file"},
      {"missing.bin", "does not exist"},
      {"quad.bin%00.txt", "NUL"},
      {"", "empty"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.uri);
    json j = quadGltf("placeholder");
    j["buffers"][0]["uri"] = c.uri;
    std::vector<std::string> opened;
    std::string path = save(d, j);
    Result<Scene> r = loadGltf(path, {}, &opened);
    expectFailure(r, path, c.mentions);
    expectConfined(opened, path);
    for (const std::string& o : opened) EXPECT_EQ(o.find("secret"), std::string::npos) << o;
  }
}

TEST(GltfUris, RelativePathsInsideTheFolderLoad) {
  TempDir d;
  writeBytes(d / "sub/quad.bin", quadBin());
  writeBytes(d / "quad copy.bin", quadBin());
  fs::create_symlink(d / "sub/quad.bin", d / "inside-link.bin");
  for (const char* uri :
       {"sub/quad.bin", "./sub/quad.bin", "sub/./quad.bin", "quad%20copy.bin", "quad+copy.bin", "inside-link.bin"}) {
    SCOPED_TRACE(uri);
    std::vector<std::string> opened;
    std::string path = save(d, quadGltf(uri));
    Result<Scene> r = loadGltf(path, {}, &opened);
    ASSERT_TRUE(r) << r.error();
    EXPECT_EQ(triangleCount(*r), 2u);
    EXPECT_EQ(opened.size(), 2u);
    expectConfined(opened, path);
  }
}

TEST(GltfUris, CurrentDirectoryIsNeverSearched) {
  // tinygltf also tries "./uri"; the sandbox maps that back into the model folder.
  TempDir cwd, d;
  writeBytes(cwd / "only-in-cwd.bin", quadBin());
  fs::path saved = fs::current_path();
  fs::current_path(cwd.path());
  std::string path = save(d, quadGltf("only-in-cwd.bin"));
  std::vector<std::string> opened;
  Result<Scene> r = loadGltf(path, {}, &opened);
  fs::current_path(saved);
  expectFailure(r, path, "does not exist");
  EXPECT_EQ(opened.size(), 1u);
}

// ---------------------------------------------------------------- accessors, buffer views, indices

TEST(GltfBounds, HugeCountsAndLengths) {
  const unsigned long long two31 = 1ull << 31, two62 = 1ull << 62;
  json j = quadGltf();
  j["accessors"][0]["count"] = two31;
  expectJsonFails(j, "accessor 0 reads past the end of bufferView 0");
  j["accessors"][0]["count"] = two62;
  expectJsonFails(j, "accessor 0 reads past");
  j = quadGltf();
  j["accessors"][0]["byteOffset"] = 18446744073709551615ull;
  expectJsonFails(j, "accessor 0 reads past");
  j = quadGltf();
  j["buffers"][0]["byteLength"] = two62;
  expectJsonFails(j, "buffer 0 declares");
  j = quadGltf();
  j["bufferViews"][0]["byteLength"] = two62;
  expectJsonFails(j, "bufferView 0 runs past the end of buffer 0");
  j = quadGltf();
  j["bufferViews"][0]["byteOffset"] = 18446744073709551615ull;
  expectJsonFails(j, "bufferView 0 runs past");
  j = quadGltf();  // no bufferView: zeros, but still far too many
  for (int a : {0, 1}) {
    j["accessors"][a].erase("bufferView");
    j["accessors"][a]["count"] = two31;
  }
  expectJsonFails(j, "POSITION accessor 0 has 2147483648 elements (limit");
  j = quadGltf();
  j["accessors"][2]["count"] = two31;
  expectJsonFails(j, "accessor 2 reads past");
}

TEST(GltfBounds, Strides) {
  json j = quadGltf();
  j["bufferViews"][0]["byteStride"] = 3;
  expectJsonFails(j, "byteStride");
  j["bufferViews"][0]["byteStride"] = 256;
  expectJsonFails(j, "byteStride");
  j["bufferViews"][0]["byteStride"] = 8;  // smaller than a VEC3 of floats
  expectJsonFails(j, "stride 8");
  j["bufferViews"][0]["byteStride"] = 16;  // 3 x 16 + 12 > 48
  expectJsonFails(j, "accessor 0 reads past");
  j["bufferViews"][0]["byteStride"] = 12;
  TempDir d;
  EXPECT_TRUE(loadJson(d, j));
  // Interleaved positions and uvs (stride 20).
  MeshData q = quadData();
  Bytes bin;
  for (int v = 0; v < 4; ++v) {
    append(bin, std::vector<float>(q.pos.begin() + 3 * v, q.pos.begin() + 3 * v + 3));
    append(bin, std::vector<float>(q.uv.begin() + 2 * v, q.uv.begin() + 2 * v + 2));
  }
  append(bin, std::vector<uint16_t>{0, 1, 2, 0, 2, 3});
  j = quadGltf();
  j["buffers"][0] = {{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}};
  j["bufferViews"] = json::array({{{"buffer", 0}, {"byteLength", 80}, {"byteStride", 20}},
                                  {{"buffer", 0}, {"byteOffset", 80}, {"byteLength", 12}}});
  j["accessors"][1] = {{"bufferView", 0}, {"byteOffset", 12}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}};
  j["accessors"][2]["bufferView"] = 1;
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  const Primitive& p = r->primitives.at(0);
  EXPECT_EQ(p.bounds.max, glm::vec3(1, 1, 0));
  for (const Vertex& v : p.vertices) EXPECT_EQ(v.uv, glm::vec2(v.position.x, v.position.y));
}

TEST(GltfBounds, OutOfRangeIndices) {
  auto with = [](const std::function<void(json&)>& change) {
    json j = quadGltf();
    change(j);
    return j;
  };
  MeshData bad = quadData();
  bad.idx[4] = 4;
  expectJsonFails(meshGltf(bad), "index 4 at position 4 is not below the vertex count 4");
  expectJsonFails(with([](json& j) { j["meshes"][0]["primitives"][0]["indices"] = 7; }), "accessor");
  expectJsonFails(with([](json& j) { j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 9; }),
                  "POSITION refers to accessor 9");
  expectJsonFails(with([](json& j) { j["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 1; }),
                  "NORMAL accessor 1 has an unsupported format");
  expectJsonFails(with([](json& j) { j["accessors"][0]["type"] = "VEC2"; }), "POSITION accessor 0");
  expectJsonFails(with([](json& j) { j["accessors"][1]["componentType"] = 5121; }), "TEXCOORD_0");  // not normalized
  expectJsonFails(with([](json& j) { j["accessors"][1]["count"] = 3; }), "TEXCOORD_0 has 3 elements");
  expectJsonFails(with([](json& j) {
                    j["accessors"][2]["componentType"] = 5126;
                    j["accessors"][2]["count"] = 3;
                  }),
                  "indices accessor 2 has an unsupported format");
  expectJsonFails(with([](json& j) { j["accessors"][2]["componentType"] = 5127; }), "componentType");
  expectJsonFails(with([](json& j) { j["nodes"][0]["mesh"] = 3; }), "node 0 refers to mesh 3");
  expectJsonFails(with([](json& j) { j["nodes"][0]["children"] = {5}; }), "node 0 has child 5");
  expectJsonFails(with([](json& j) { j["scenes"][0]["nodes"] = {0, 9}; }), "the scene lists node 9");
  expectJsonFails(with([](json& j) { j["scene"] = 3; }), "the default scene 3");
  expectJsonFails(with([](json& j) { j["meshes"][0]["primitives"][0]["material"] = 4; }), "material 4 does not exist");
  expectJsonFails(with([](json& j) { j["meshes"][0]["primitives"][0]["mode"] = 7; }), "mode 7");
  expectJsonFails(with([](json& j) { j["accessors"][0]["bufferView"] = 8; }), "bufferView");
  expectJsonFails(with([](json& j) { j["bufferViews"][0]["buffer"] = 2; }), "buffer");
  expectJsonFails(with([](json& j) {
                    j["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}};
                  }),
                  "refers to texture 0");
  expectJsonFails(with([](json& j) {
                    j["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}};
                    j["textures"] = {{{"source", 2}}};
                  }),
                  "refers to image 2");
  expectJsonFails(with([](json& j) {
                    j["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}};
                    j["textures"] = {{{"source", 0}, {"sampler", 1}}};
                    j["images"] = {{{"uri", "r.png"}}};
                  }),
                  "refers to sampler 1");
  expectJsonFails(with([](json& j) { j["nodes"][0]["matrix"] = std::vector<double>(15, 1.0); }), "15 values");
  expectJsonFails(with([](json& j) { j["nodes"][0]["rotation"] = {0, 0, 1}; }), "rotation has 3 values");
}

TEST(GltfSparse, SubstitutesAndChecksBounds) {
  // Vertex 2 of the quad moved to (2, 2, 0) by a sparse substitution stored after the quad data.
  Bytes bin = quadBin();
  append(bin, std::vector<uint16_t>{2, 0});
  append(bin, std::vector<float>{2, 2, 0});
  auto model = [&](const json& sparse) {
    json j = quadGltf();
    j["buffers"][0] = {{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}};
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 92}, {"byteLength", 4}});
    j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 12}});
    j["accessors"][0]["sparse"] = sparse;
    return j;
  };
  json sparse = {
      {"count", 1}, {"indices", {{"bufferView", 3}, {"componentType", 5123}}}, {"values", {{"bufferView", 4}}}};
  TempDir d;
  Result<Scene> r = loadJson(d, model(sparse));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->bounds.max, glm::vec3(2, 2, 0));
  json zeros = model(sparse);  // no bufferView: zeros, then the substitution
  zeros["accessors"][0].erase("bufferView");
  r = loadJson(d, zeros);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(triangleCount(*r), 0u);  // three of the four vertices are at the origin
  EXPECT_TRUE(hasWarning(*r, "zero-area"));

  Bytes saved = bin;
  bin[92] = 9;  // the sparse index
  expectJsonFails(model(sparse), "sparse index 9 is not below count 4");
  bin = saved;
  // Each broken variant of the sparse object: the JSON pointer changed, its value, the error.
  const struct {
    const char* pointer;
    int value;
    const char* error;
  } broken[] = {{"/count", 3, "sparse indices run past"},
                {"/values/byteOffset", 4, "sparse values run past"},
                {"/count", 5, "sparse count 5"},
                {"/indices/componentType", 5126, "sparse indices have componentType"},
                {"/values/byteOffset", -4, "sparse values run past"}};
  for (const auto& b : broken) {
    json variant = sparse;
    variant[json::json_pointer(b.pointer)] = b.value;
    SCOPED_TRACE(b.pointer);
    expectJsonFails(model(variant), b.error);
  }
}

TEST(GltfJson, DeepNestingIsRefusedWithoutCrashing) {
  // tinygltf 2.7 recurses per nesting level of "extras" and crashes on this 200 KB file.
  std::string extras(100000, '[');
  extras += std::string(100000, ']');
  std::string text = quadGltf().dump();
  text.insert(text.size() - 1, ",\"extras\":" + extras);
  TempDir d;
  writeText(d / "deep.gltf", text);
  expectFailure(loadGltf(d / "deep.gltf"), d / "deep.gltf", "nested deeper");
  Bytes glb = makeGlb(text, {});
  writeBytes(d / "deep.glb", glb);
  expectFailure(loadGltf(d / "deep.glb"), d / "deep.glb", "nested deeper");
}

// ---------------------------------------------------------------- nodes

json chain(int depth) {
  json j = quadGltf();
  j["nodes"] = json::array();
  for (int i = 0; i < depth; ++i) {
    json n = {{"translation", {0.0, 0.0, 0.5}}};
    if (i + 1 < depth) n["children"] = {i + 1};
    else n["mesh"] = 0;
    j["nodes"].push_back(n);
  }
  return j;
}

TEST(GltfNodes, CyclesDepthAndInstancing) {
  json self = quadGltf();
  self["nodes"][0]["children"] = {0};
  expectJsonFails(self, "cycle");
  json two = quadGltf();
  two["nodes"] = {{{"mesh", 0}, {"children", {1}}}, {{"children", {0}}}};
  expectJsonFails(two, "node cycle: node 0 is its own ancestor (via node 1)");
  json noRoot = two;
  noRoot.erase("scenes");
  noRoot.erase("scene");
  expectJsonFails(noRoot, "cycle");

  TempDir d;
  Result<Scene> deep = loadJson(d, chain(256));
  ASSERT_TRUE(deep) << deep.error();
  EXPECT_NEAR(deep->bounds.min.z, 128.0f, 1e-3f);  // 256 translations of 0.5 composed
  expectJsonFails(chain(257), "deeper than 256");
  expectJsonFails(chain(20), "deeper than 10", GltfLimits{.maxNodeDepth = 10});

  // A node with two parents (and a parent listing a child twice) is instancing, not a cycle.
  json shared = quadGltf();
  shared["nodes"] = {{{"children", {2, 2}}}, {{"children", {2}}, {"translation", {5, 0, 0}}}, {{"mesh", 0}}};
  shared["scenes"][0]["nodes"] = {0, 1};
  Result<Scene> r = loadJson(d, shared);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->primitives.size(), 3u);
  EXPECT_NEAR(r->bounds.max.x, 6.0f, 1e-5f);

  // No scenes: every node that is nobody's child is a root.
  json roots = shared;
  roots.erase("scenes");
  roots.erase("scene");
  r = loadJson(d, roots);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->primitives.size(), 3u);
}

TEST(GltfNodes, ExponentialDagIsCutShort) {
  // Node i lists node i+1 twice: 2^40 paths. With a mesh the triangle budget stops it, without the
  // node-instance limit does; either way quickly.
  json j = quadGltf();
  j["nodes"] = json::array();
  for (int i = 0; i < 40; ++i) j["nodes"].push_back({{"children", {i + 1, i + 1}}});
  j["nodes"].push_back({{"mesh", 0}});
  auto start = std::chrono::steady_clock::now();
  expectJsonFails(j, "triangles", GltfLimits{.maxTriangles = 1000});
  j["nodes"][40].erase("mesh");
  expectJsonFails(j, "node instances");
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(20));
}

TEST(GltfNodes, TransformsAreComposedAndApplied) {
  TempDir d;
  json j = quadGltf();
  j["nodes"] = {{{"children", {1}}, {"translation", {10, 0, 0}}},
                {{"mesh", 0}, {"rotation", {0, 0, 2, 0}}, {"scale", {2, 2, 2}}}};  // 180 deg about z, unnormalised
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  EXPECT_NEAR(r->bounds.min.x, 8.0f, 1e-5f);
  EXPECT_NEAR(r->bounds.max.x, 10.0f, 1e-5f);
  EXPECT_NEAR(r->bounds.min.y, -2.0f, 1e-5f);
  for (const Vertex& v : r->primitives.at(0).vertices) EXPECT_NEAR(v.normal.z, 1.0f, 1e-5f);

  j = quadGltf();
  j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 3, 4, 5, 1};
  r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->bounds.min, glm::vec3(3, 4, 5));
}

// Every triangle's geometric normal (counter-clockwise) agrees with its vertex normals.
void expectFrontFacesMatchNormals(const Scene& s) {
  for (const Primitive& p : s.primitives)
    for (size_t t = 0; t < p.indices.size(); t += 3) {
      const Vertex &a = p.vertices[p.indices[t]], &b = p.vertices[p.indices[t + 1]], &c = p.vertices[p.indices[t + 2]];
      glm::vec3 n = glm::cross(b.position - a.position, c.position - a.position);
      EXPECT_GT(glm::dot(n, a.normal + b.normal + c.normal), 0.0f);
    }
}

TEST(GltfNodes, MirrorsKeepCounterClockwiseFrontFaces) {
  TempDir d;
  MeshData withNormals = quadData();
  withNormals.nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  for (const MeshData& m : {quadData(), withNormals}) {
    for (const json& scale : {json{-1, 1, 1}, json{1, -2, 1}, json{-1, -1, -1}, json{1, 1, 1}}) {
      json j = meshGltf(m);
      j["nodes"][0]["scale"] = scale;
      Result<Scene> r = loadJson(d, j);
      ASSERT_TRUE(r) << r.error();
      EXPECT_EQ(triangleCount(*r), 2u);
      expectSane(*r);
      expectFrontFacesMatchNormals(*r);
    }
  }
}

TEST(GltfNodes, DegenerateOrOverflowingTransformsSkipTheMesh) {
  TempDir d;
  struct Case {
    json node;
    const char* warning;
  };
  const Case cases[] = {
      {{{"mesh", 0}, {"scale", {1e39, 0, -1e39}}}, "zero scale"},
      {{{"mesh", 0}, {"scale", {1, 1, 0}}}, "zero scale"},
      {{{"mesh", 0}, {"rotation", {0, 0, 0, 0}}}, "non-finite"},
      {{{"mesh", 0}, {"scale", {1e300, 1e300, 1e300}}}, "overflow"},
      {{{"mesh", 0}, {"matrix", {1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}}, "determinant"},
      {{{"mesh", 0}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1}}}, "projective"},
      {{{"mesh", 0}, {"translation", {1e39, 0, 0}}}, "overflow"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.node.dump());
    json j = quadGltf();
    j["nodes"][0] = c.node;
    Result<Scene> r = loadJson(d, j);
    ASSERT_TRUE(r) << r.error();
    EXPECT_TRUE(r->primitives.empty());
    EXPECT_TRUE(hasWarning(*r, c.warning)) << (r->warnings.empty() ? "" : r->warnings[0]);
    EXPECT_TRUE(hasWarning(*r, "no triangles"));
  }
  // A tiny but regular scale is fine.
  json j = quadGltf();
  j["nodes"][0]["scale"] = {1e-20, 1e-20, 1e-20};
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(triangleCount(*r), 2u);
  expectSane(*r);
}

// ---------------------------------------------------------------- repairs

TEST(GltfRepairs, DegenerateAndNonFiniteTriangles) {
  MeshData m = quadData();
  float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  m.pos.insert(m.pos.end(), {nan, 0, 0, 0, inf, 0, 5, 5, 5});
  m.uv.insert(m.uv.end(), {0, 0, 0, 0, nan, 1});
  m.idx.insert(m.idx.end(), {0, 1, 1, 4, 0, 1, 5, 1, 2, 0, 2, 0, 6, 0, 1});  // 2 zero-area, 2 non-finite, 1 fine
  TempDir d;
  Result<Scene> r = loadJson(d, meshGltf(m));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(triangleCount(*r), 3u);
  expectSane(*r);
  EXPECT_TRUE(hasWarning(*r, "model.gltf: 2 zero-area triangle(s) skipped"));
  EXPECT_TRUE(hasWarning(*r, "2 triangle(s) with non-finite positions"));
  EXPECT_TRUE(hasWarning(*r, "1 non-finite texture coordinate"));
  EXPECT_EQ(r->primitives[0].vertices.size(), 5u);  // unused vertices are not kept

  MeshData allBad = quadData();
  allBad.idx = {0, 0, 1, 2, 2, 2};
  r = loadJson(d, meshGltf(allBad));
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->primitives.empty());
  EXPECT_TRUE(hasWarning(*r, "left without triangles dropped"));
  EXPECT_TRUE(hasWarning(*r, "no triangles"));
}

TEST(GltfRepairs, NormalsGeneratedAndReplaced) {
  TempDir d;
  // A tent: two faces meeting at the ridge x = 0; shared ridge vertices get the averaged normal.
  MeshData tent{{-1, 0, 0, 0, 1, 0, 0, 1, 1, -1, 0, 1, 1, 0, 0, 1, 0, 1}, {}, {}, {0, 2, 1, 0, 3, 2, 1, 5, 4, 1, 2, 5}};
  Result<Scene> r = loadJson(d, meshGltf(tent));
  ASSERT_TRUE(r) << r.error();
  expectSane(*r);
  EXPECT_TRUE(hasWarning(*r, "smooth normals generated"));
  for (const Vertex& v : r->primitives.at(0).vertices) {
    if (v.position.x == 0.0f) {  // ridge: area-weighted sum of two faces on one side and one on the other
      float side = v.position.z == 0.0f ? 1.0f : -1.0f;
      EXPECT_NEAR(glm::distance(v.normal, glm::normalize(glm::vec3(side, 3, 0))), 0.0f, 1e-5f);
    } else {
      EXPECT_NEAR(std::abs(v.normal.x), std::sqrt(0.5f), 1e-5f);
    }
  }
  expectFrontFacesMatchNormals(*r);

  MeshData broken = quadData();
  float nan = std::numeric_limits<float>::quiet_NaN();
  broken.nrm = {0, 0, 1, 0, 0, 0, nan, 0, 1, 0, 0, 5};  // zero, NaN, unnormalised
  r = loadJson(d, meshGltf(broken));
  ASSERT_TRUE(r) << r.error();
  expectSane(*r);
  EXPECT_TRUE(hasWarning(*r, "2 zero-length or non-finite normal(s) replaced"));
  for (const Vertex& v : r->primitives.at(0).vertices) EXPECT_NEAR(v.normal.z, 1.0f, 1e-5f);
}

TEST(GltfRepairs, PrimitiveModes) {
  TempDir d;
  MeshData strip{{0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 0, 2, 0}, {}, {}, {}, 5};  // zig-zag strip: 3 triangles
  MeshData fan{{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, {}, {}, {}, 6};
  MeshData list = quadData();
  list.idx.push_back(1);  // a trailing index
  MeshData unindexed{{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1, 0, 0, 1, 0}, {}, {}, {}, 4};
  struct Case {
    MeshData mesh;
    size_t triangles;
    const char* warning;
  };
  for (const Case& c : {Case{strip, 3, ""}, Case{fan, 2, ""}, Case{list, 2, "trailing"}, Case{unindexed, 2, ""}}) {
    Result<Scene> r = loadJson(d, meshGltf(c.mesh));
    ASSERT_TRUE(r) << r.error();
    EXPECT_EQ(triangleCount(*r), c.triangles);
    expectSane(*r);
    for (const Vertex& v : r->primitives.at(0).vertices) EXPECT_NEAR(v.normal.z, 1.0f, 1e-5f);  // all front-facing +z
    if (*c.warning) { EXPECT_TRUE(hasWarning(*r, c.warning)); }
  }
  for (int mode : {0, 1, 2, 3}) {
    MeshData points = quadData();
    points.mode = mode;
    Result<Scene> r = loadJson(d, meshGltf(points));
    ASSERT_TRUE(r) << r.error();
    EXPECT_TRUE(r->primitives.empty());
    EXPECT_TRUE(hasWarning(*r, "point/line primitive(s) skipped"));
  }
  json noPosition = quadGltf();
  noPosition["meshes"][0]["primitives"][0]["attributes"].erase("POSITION");
  Result<Scene> r = loadJson(d, noPosition);
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(hasWarning(*r, "without POSITION"));
}

TEST(GltfRepairs, EmptyScenesAreValid) {
  TempDir d;
  json j = quadGltf();
  j["scenes"][0]["nodes"] = json::array();
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->primitives.empty());
  EXPECT_TRUE(r->bounds.empty());
  EXPECT_TRUE(hasWarning(*r, "no triangles"));
}

TEST(GltfRepairs, MaterialsAndQuantisedUvs) {
  TempDir d;
  json j = quadGltf();
  j["materials"][0]["pbrMetallicRoughness"]["roughnessFactor"] = 3.0;
  j["materials"][0]["doubleSided"] = true;
  j["materials"].push_back(json::object());  // unused: not converted
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r->materials.size(), 1u);
  EXPECT_EQ(r->materials[0].roughnessFactor, 1.0f);
  EXPECT_TRUE(r->materials[0].doubleSided);
  EXPECT_TRUE(hasWarning(*r, "clamped"));
  j["materials"][0] = json::object();
  r = loadJson(d, j);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->materials.at(0).roughnessFactor, 1.0f);  // the glTF default
  // Normalised unsigned-short texture coordinates.
  Bytes bin = quadBin();
  append(bin, std::vector<uint16_t>{0, 0, 65535, 0, 65535, 65535, 0, 65535});
  j = quadGltf();
  j["buffers"][0] = {{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}};
  j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 92}, {"byteLength", 16}});
  j["accessors"][1] = {
      {"bufferView", 3}, {"componentType", 5123}, {"normalized", true}, {"count", 4}, {"type", "VEC2"}};
  r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  for (const Vertex& v : r->primitives.at(0).vertices) EXPECT_EQ(v.uv, glm::vec2(v.position.x, v.position.y));
  j["meshes"][0]["primitives"][0]["attributes"].erase("TEXCOORD_0");
  r = loadJson(d, j);
  ASSERT_TRUE(r);
  EXPECT_FALSE(r->primitives.at(0).hasUv);
}

// ---------------------------------------------------------------- roughness images

void writeImageFile(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type, const void* pixels) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << OIIO::geterror();
  ASSERT_TRUE(out->open(path, OIIO::ImageSpec(w, h, channels, type)));
  ASSERT_TRUE(out->write_image(type, pixels));
  out->close();
}

// 4 x 2 RGB, G = 10 * pixel index.
Bytes roughnessPng(const TempDir& d) {
  std::vector<unsigned char> rgb;
  for (int i = 0; i < 8; ++i) rgb.insert(rgb.end(), {200, (unsigned char)(10 * i), 7});
  writeImageFile(d / "made.png", 4, 2, 3, OIIO::TypeDesc::UINT8, rgb.data());
  return readBytes(d / "made.png");
}

const std::vector<unsigned char> kGreen = {0, 10, 20, 30, 40, 50, 60, 70};

json texturedQuad(const json& image, const json& sampler = nullptr) {
  json j = quadGltf();
  j["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}};
  j["textures"] = {{{"source", 0}}};
  if (!sampler.is_null()) {
    j["samplers"] = {sampler};
    j["textures"][0]["sampler"] = 0;
  }
  j["images"] = {image};
  return j;
}

// quadGltf() in a GLB whose BIN chunk holds the quad and then `image`, used as the roughness texture.
Bytes roughnessGlb(const Bytes& image) {
  Bytes bin = quadBin();
  bin.insert(bin.end(), image.begin(), image.end());
  json j = texturedQuad({{"bufferView", 3}, {"mimeType", "image/png"}});
  j["buffers"][0] = {{"byteLength", bin.size()}};
  j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 92}, {"byteLength", image.size()}});
  return makeGlb(j.dump(), bin);
}

uint32_t crc32(const unsigned char* p, size_t n) {
  uint32_t c = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return ~c;
}

// A 60-byte PNG whose header claims w x h pixels (a decompression bomb's first bytes).
Bytes pngClaiming(uint32_t w, uint32_t h) {
  Bytes b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  auto be32 = [&](uint32_t v) { b.insert(b.end(), {uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)}); };
  auto chunk = [&](const char* type, const Bytes& data) {
    be32(uint32_t(data.size()));
    size_t start = b.size();
    b.insert(b.end(), type, type + 4);
    b.insert(b.end(), data.begin(), data.end());
    be32(crc32(b.data() + start, b.size() - start));
  };
  Bytes ihdr;
  for (uint32_t v : {w, h}) ihdr.insert(ihdr.end(), {uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)});
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});
  chunk("IHDR", ihdr);
  chunk("IDAT", {0x78, 0x9c, 0x03, 0x00});
  chunk("IEND", {});
  return b;
}

TEST(GltfImages, GreenChannelFromFileDataUriAndBufferView) {
  TempDir d;
  Bytes png = roughnessPng(d);
  writeBytes(d / "r.png", png);
  json sampler = {{"wrapS", 33071}, {"wrapT", 33648}};
  for (const json& image : {json{{"uri", "r.png"}}, json{{"uri", "data:image/png;base64," + base64(png)}}}) {
    Result<Scene> r = loadJson(d, texturedQuad(image, sampler));
    ASSERT_TRUE(r) << r.error();
    ASSERT_EQ(r->textures.size(), 1u);
    EXPECT_EQ(r->textures[0].width, 4);
    EXPECT_EQ(r->textures[0].height, 2);
    EXPECT_EQ(r->textures[0].texels, kGreen);
    EXPECT_EQ(r->textures[0].wrapS, Wrap::ClampToEdge);
    EXPECT_EQ(r->textures[0].wrapT, Wrap::MirroredRepeat);
    EXPECT_EQ(r->materials.at(0).roughnessTexture, 0);
  }
  writeBytes(d / "r.glb", roughnessGlb(png));
  Result<Scene> r = loadGltf(d / "r.glb");
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r->textures.size(), 1u);
  EXPECT_EQ(r->textures[0].texels, kGreen);
  EXPECT_EQ(r->textures[0].wrapS, Wrap::Repeat);  // no sampler
  // An unknown wrap mode falls back to REPEAT with a warning.
  r = loadJson(d, texturedQuad({{"uri", "r.png"}}, {{"wrapS", 1234}}));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->textures.at(0).wrapS, Wrap::Repeat);
  EXPECT_TRUE(hasWarning(*r, "wrap mode 1234"));
}

TEST(GltfImages, SixteenBitGreyIsQuantised) {
  TempDir d;
  std::vector<uint16_t> grey = {0, 65535, 25700, 32896};
  writeImageFile(d / "g16.png", 4, 1, 1, OIIO::TypeDesc::UINT16, grey.data());
  Result<Scene> r = loadJson(d, texturedQuad({{"uri", "g16.png"}}));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->textures.at(0).texels, (std::vector<unsigned char>{0, 255, 100, 128}));
}

TEST(GltfImages, BadRoughnessImagesFail) {
  TempDir d;
  Bytes png = roughnessPng(d);
  writeBytes(d / "huge.png", pngClaiming(100000, 100000));
  writeBytes(d / "cut.png", Bytes(png.begin(), png.begin() + long(png.size() / 2)));
  writeText(d / "gif.png", "GIF89a not really");
  writeBytes(d / "bad-idat.png", pngClaiming(4, 2));  // complete chunks, but no pixel data inside
  writeBytes(d / "r.png", png);
  std::string huge = save(d, texturedQuad({{"uri", "huge.png"}}));
  expectFailure(loadGltf(huge), huge, "is 100000 x 100000 pixels (limit");
  struct Case {
    json image;
    const char* mentions;
  };
  for (const Case& c : {Case{{{"uri", "cut.png"}}, "truncated PNG"}, Case{{{"uri", "gif.png"}}, "not a PNG or JPEG"},
                        Case{{{"uri", "bad-idat.png"}}, "cannot be decoded"}, Case{{{"uri", "../r.png"}}, ".."},
                        Case{{{"uri", "nope.png"}}, "does not exist"}, Case{{{"uri", "/etc/passwd"}}, "absolute"},
                        Case{{{"bufferView", 9}}, "bufferView"}}) {
    SCOPED_TRACE(c.image.dump());
    std::vector<std::string> opened;
    std::string path = save(d, texturedQuad(c.image));
    expectFailure(loadGltf(path, {}, &opened), path, c.mentions);
    expectConfined(opened, path);
  }
  std::string path = save(d, texturedQuad({{"uri", "r.png"}}));
  expectFailure(loadGltf(path, GltfLimits{.maxImageDimension = 2}), path, "4 x 2 pixels (limit 2");
  expectFailure(loadGltf(path, GltfLimits{.maxImagePixels = 7}), path, "limit");
  // A bufferView image whose view runs past the buffer.
  Bytes glb = roughnessGlb(png);
  writeBytes(d / "past.glb", glb);
  json j = texturedQuad({{"bufferView", 3}});
  j["buffers"][0] = {{"byteLength", 92 + png.size()}};
  j["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 92}, {"byteLength", png.size() + 1000}});
  Bytes bin = quadBin();
  bin.insert(bin.end(), png.begin(), png.end());
  writeBytes(d / "past.glb", makeGlb(j.dump(), bin));
  expectFailure(loadGltf(d / "past.glb"), d / "past.glb", "runs past the end of buffer 0");
}

TEST(GltfImages, UnusedImagesAreNeitherReadNorDecoded) {
  TempDir d;
  Bytes png = roughnessPng(d);
  writeBytes(d / "base.png", png);
  json j = quadGltf();
  j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  j["materials"][0]["normalTexture"] = {{"index", 1}};
  j["textures"] = {{{"source", 0}}, {{"source", 1}}, {{"source", 2}}};
  j["images"] = {{{"uri", "base.png"}}, {{"uri", "../../etc/passwd"}}, {{"uri", "data:image/png;base64,AAAA"}}};
  std::vector<std::string> opened;
  std::string path = save(d, j);
  Result<Scene> r = loadGltf(path, {}, &opened, SceneContent{false, false});
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->textures.empty());
  EXPECT_EQ(opened, std::vector<std::string>{path});
  // With normal maps on, the normal map is needed (and its URI refused); with the tint, the base colour.
  opened.clear();
  expectFailure(loadGltf(path, {}, &opened), path, "'..' component");
  expectConfined(opened, path);
  opened.clear();
  r = loadGltf(path, {}, &opened, SceneContent{false, true});
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r->textures.size(), 1u);
  EXPECT_EQ(r->textures[0].channels, 4);
  EXPECT_TRUE(r->textures[0].srgb);
  EXPECT_EQ(r->materials.at(0).baseColorTexture, 0);
  EXPECT_EQ(opened, (std::vector<std::string>{path, d / "base.png"}));
  // A roughness texture on a texture coordinate set beyond TEXCOORD_1 is ignored with a warning.
  j["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}, {"texCoord", 2}};
  j["materials"][0].erase("normalTexture");
  r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->textures.empty());
  EXPECT_EQ(r->materials.at(0).roughnessTexture, -1);
  EXPECT_TRUE(hasWarning(*r, "TEXCOORD_2, ignored (only TEXCOORD_0 and TEXCOORD_1)"));
}

// ---------------------------------------------------------------- normal maps, base colour, extensions

// A w x h RGB PNG, texel (i, j) = f(i, j).
Bytes rgbPng(const TempDir& d, int w, int h, const std::function<std::array<unsigned char, 3>(int, int)>& f) {
  std::vector<unsigned char> rgb;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      auto c = f(i, j);
      rgb.insert(rgb.end(), c.begin(), c.end());
    }
  writeImageFile(d / "made-rgb.png", w, h, 3, OIIO::TypeDesc::UINT8, rgb.data());
  return readBytes(d / "made-rgb.png");
}

// quadGltf() with a normal map (a 2 x 2 PNG in a data: URI) on material 0; `normalTexture` extra fields.
json normalMappedQuad(const TempDir& d, const json& extra = json::object()) {
  json j = quadGltf();
  Bytes png = rgbPng(d, 2, 2, [](int i, int k) {
    return std::array<unsigned char, 3>{uint8_t(100 + i), uint8_t(150 + k), 250};
  });
  j["materials"][0]["normalTexture"] = {{"index", 0}};
  j["materials"][0]["normalTexture"].update(extra);
  j["textures"] = {{{"source", 0}}};
  j["images"] = {{{"uri", "data:image/png;base64," + base64(png)}}};
  return j;
}

// The tangent frame's invariants: unit, perpendicular to the normal, w = +-1.
void expectFrame(const Primitive& p) {
  ASSERT_EQ(p.tangents.size(), p.vertices.size());
  for (size_t i = 0; i < p.tangents.size(); ++i) {
    const glm::vec3 t(p.tangents[i]);
    EXPECT_NEAR(glm::length(t), 1.0f, 1e-5f) << i;
    EXPECT_NEAR(glm::dot(t, p.vertices[i].normal), 0.0f, 1e-5f) << i;
    EXPECT_TRUE(p.tangents[i].w == 1.0f || p.tangents[i].w == -1.0f) << i;
  }
}

TEST(GltfNormalMaps, OpenedOnlyWhenUsed) {
  const std::string path = kGood + "TwoSidedPlane/glTF/TwoSidedPlane.gltf";
  struct Case {
    SceneContent content;
    bool normal, base;
  };
  for (const Case& c : {Case{{false, false}, false, false}, Case{{true, false}, true, false},
                        Case{{false, true}, false, true}, Case{{true, true}, true, true}}) {
    SCOPED_TRACE(std::to_string(c.content.normalMaps) + std::to_string(c.content.baseColor));
    std::vector<std::string> opened;
    Result<Scene> r = loadGltf(path, {}, &opened, c.content);
    ASSERT_TRUE(r) << r.error();
    EXPECT_EQ(r->content.normalMaps, c.content.normalMaps);
    EXPECT_EQ(r->content.baseColor, c.content.baseColor);
    bool normalOpened = false, baseOpened = false;
    for (const std::string& p : opened) {
      normalOpened |= p.find("_Normal") != std::string::npos;
      baseOpened |= p.find("BaseColor") != std::string::npos;
    }
    EXPECT_EQ(normalOpened, c.normal);
    EXPECT_EQ(baseOpened, c.base);
    EXPECT_EQ(r->textures.size(), size_t(1 + c.normal + c.base));
    const Material& m = r->materials.at(0);
    EXPECT_EQ(m.normalTexture >= 0, c.normal);
    EXPECT_EQ(m.baseColorTexture >= 0, c.base);
    EXPECT_EQ(r->primitives.at(0).tangents.empty(), !c.normal);  // tangents only for normal maps
    if (c.normal) {
      const Texture& t = r->textures.at(size_t(m.normalTexture));
      EXPECT_EQ(t.channels, 4);
      EXPECT_FALSE(t.srgb);
      EXPECT_EQ(t.texels.size(), size_t(256 * 256 * 4));
      expectFrame(r->primitives[0]);
      EXPECT_TRUE(r->warnings.empty()) << r->warnings[0];  // TANGENT in the file
    }
    if (c.base) {
      EXPECT_TRUE(r->textures.at(size_t(m.baseColorTexture)).srgb);
      EXPECT_EQ(m.baseColorFactor, glm::vec4(1.0f));
    }
  }
}

// Without TANGENT, the generated frame is the one the file's exporter wrote (MikkTSpace on the glTF UVs:
// the bitangent w cross(n, t) points along +dp/dv).
TEST(GltfNormalMaps, GeneratedTangentsMatchTheFiles) {
  TempDir d;
  for (const char* f : {"TwoSidedPlane.gltf", "TwoSidedPlane.bin", "TwoSidedPlane_Normal.png",
                        "TwoSidedPlane_BaseColor.png", "TwoSidedPlane_MetallicRoughness.png"})
    fs::copy_file(kGood + "TwoSidedPlane/glTF/" + f, d / f);
  Result<Scene> file = loadGltf(d / "TwoSidedPlane.gltf");
  ASSERT_TRUE(file) << file.error();
  json j = json::parse(readBytes(d / "TwoSidedPlane.gltf"));
  j["meshes"][0]["primitives"][0]["attributes"].erase("TANGENT");
  Result<Scene> made = loadJson(d, j);
  ASSERT_TRUE(made) << made.error();
  EXPECT_TRUE(hasWarning(*made, "tangents generated"));
  const Primitive &a = file->primitives.at(0), &b = made->primitives.at(0);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  expectFrame(b);
  for (size_t i = 0; i < a.tangents.size(); ++i) {
    EXPECT_NEAR(glm::distance(glm::vec3(a.tangents[i]), glm::vec3(b.tangents[i])), 0.0f, 1e-4f) << i;
    EXPECT_EQ(a.tangents[i].w, b.tangents[i].w) << i;
  }
}

TEST(GltfNormalMaps, TangentsFollowTheNodeTransform) {
  TempDir d;
  MeshData m = quadData();
  m.nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.tan = {1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1};
  json j = meshGltf(m);
  j["materials"] = normalMappedQuad(d)["materials"];
  j["textures"] = normalMappedQuad(d)["textures"];
  j["images"] = normalMappedQuad(d)["images"];
  j["meshes"][0]["primitives"][0]["material"] = 0;
  // A quarter turn about +z, then a mirror in x (scale -1): the tangent +x turns to +y, then stays +y, and
  // the mirror flips the handedness (and the winding, kept counter-clockwise).
  j["nodes"] = {{{"mesh", 0}, {"rotation", {0, 0, std::sqrt(0.5), std::sqrt(0.5)}}}};
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  expectFrame(r->primitives.at(0));
  for (const glm::vec4& t : r->primitives[0].tangents) {
    EXPECT_NEAR(glm::distance(glm::vec3(t), glm::vec3(0, 1, 0)), 0.0f, 1e-6f);
    EXPECT_EQ(t.w, 1.0f);
  }
  j["nodes"] = {{{"mesh", 0}, {"scale", {-2, 1, 1}}}};
  r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  expectFrame(r->primitives.at(0));
  for (const glm::vec4& t : r->primitives[0].tangents) {
    EXPECT_NEAR(glm::distance(glm::vec3(t), glm::vec3(-1, 0, 0)), 0.0f, 1e-6f);
    EXPECT_EQ(t.w, -1.0f);
  }
  // The generated frame agrees: the same quad without TANGENT, mirrored.
  m.tan.clear();
  json g = meshGltf(m);
  for (const char* k : {"materials", "textures", "images"}) g[k] = j[k];
  g["meshes"][0]["primitives"][0]["material"] = 0;
  g["nodes"] = j["nodes"];
  r = loadJson(d, g);
  ASSERT_TRUE(r) << r.error();
  for (const glm::vec4& t : r->primitives.at(0).tangents) {
    EXPECT_NEAR(glm::distance(glm::vec3(t), glm::vec3(-1, 0, 0)), 0.0f, 1e-6f);
    EXPECT_EQ(t.w, -1.0f);
  }
}

// Two quads side by side, the left one's u mirrored (u = |x|): the handedness flips at x = 0, where the
// shared vertices are split so that each side keeps its own tangent.
TEST(GltfNormalMaps, MirroredUvSeamsSplitVertices) {
  TempDir d;
  MeshData m;
  m.pos = {-1, 0, 0, 0, 0, 0, 1, 0, 0, -1, 1, 0, 0, 1, 0, 1, 1, 0};
  m.nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.uv = {1, 0, 0, 0, 1, 0, 1, 1, 0, 1, 1, 1};
  m.idx = {0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4};
  json j = meshGltf(m);
  json q = normalMappedQuad(d);
  for (const char* k : {"materials", "textures", "images"}) j[k] = q[k];
  j["meshes"][0]["primitives"][0]["material"] = 0;
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(hasWarning(*r, "2 vertex(es) split at mirrored"));
  const Primitive& p = r->primitives.at(0);
  EXPECT_EQ(p.vertices.size(), 8u);
  expectFrame(p);
  for (size_t f = 0; f < p.indices.size(); f += 3) {
    const bool left = (p.vertices[p.indices[f]].position.x + p.vertices[p.indices[f + 1]].position.x +
                       p.vertices[p.indices[f + 2]].position.x) < 0.0f;
    for (size_t k = f; k < f + 3; ++k) {
      const glm::vec4 t = p.tangents[p.indices[k]];
      // Right: u along +x, v along +y, cross(+z, +x) = +y: w = +1. Left: u along -x: t = -x, w = -1.
      EXPECT_NEAR(glm::distance(glm::vec3(t), glm::vec3(left ? -1 : 1, 0, 0)), 0.0f, 1e-6f);
      EXPECT_EQ(t.w, left ? -1.0f : 1.0f);
    }
  }
}

TEST(GltfNormalMaps, DegenerateUvsAndBadTangentsAreRepaired) {
  TempDir d;
  MeshData m = quadData();
  m.nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.uv = {0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5};
  json q = normalMappedQuad(d);
  auto withMap = [&](json j) {
    for (const char* k : {"materials", "textures", "images"}) j[k] = q[k];
    j["meshes"][0]["primitives"][0]["material"] = 0;
    return j;
  };
  Result<Scene> r = loadJson(d, withMap(meshGltf(m)));
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(hasWarning(*r, "4 vertex(es) whose triangles all have degenerate normal-map UVs"));
  expectFrame(r->primitives.at(0));
  // Zero, NaN, Inf and normal-parallel TANGENTs: replaced by the generated (+x for this quad's UVs).
  m = quadData();
  m.nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  m.tan = {0, 0, 0, 1, nan, 0, 0, 1, inf, 0, 0, 1, 0, 0, 1, 1};
  r = loadJson(d, withMap(meshGltf(m)));
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(hasWarning(*r, "4 zero-length, non-finite or normal-parallel TANGENT(s) replaced"));
  expectFrame(r->primitives.at(0));
  for (const glm::vec4& t : r->primitives[0].tangents)
    EXPECT_NEAR(glm::distance(glm::vec3(t), glm::vec3(1, 0, 0)), 0.0f, 1e-6f);
  // A tangent off the normal's plane is made perpendicular; w = 0 counts as +1, a NaN w is replaced.
  m.tan = {1, 0, 1, 0, 1, 0, 1, -3, 1, 0, 0, nan, 1, 0, 0, 1};
  r = loadJson(d, withMap(meshGltf(m)));
  ASSERT_TRUE(r) << r.error();
  const auto& t = r->primitives.at(0).tangents;
  EXPECT_EQ(t[0], glm::vec4(1, 0, 0, 1));
  EXPECT_EQ(t[1], glm::vec4(1, 0, 0, -1));
  EXPECT_TRUE(hasWarning(*r, "1 zero-length, non-finite"));
  // No TEXCOORD_0: no tangents, drawn without the map.
  m = quadData();
  m.uv.clear();
  r = loadJson(d, withMap(meshGltf(m)));
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->primitives.at(0).tangents.empty());
  EXPECT_TRUE(hasWarning(*r, "without the map's UV set drawn without the normal map"));
}

// Scrambled vertex data (found by fuzz_gltf): corners whose dp/du runs nearly along the vertex normal and
// tangent sums that cancel to 1e-12 x the normal leave only rounding in the tangent plane; those corners and
// sums count as degenerate, so every tangent is still unit and perpendicular.
TEST(GltfNormalMaps, RoundingNeverMakesATangent) {
  const std::string path = DIFFENV_TEST_DATA_DIR "/hard/tangent-rounding.glb";
  Result<Scene> r = loadGltf(path, {}, nullptr, SceneContent{true, true});
  ASSERT_TRUE(r) << r.error();
  ASSERT_FALSE(r->primitives.empty());
  for (const Primitive& p : r->primitives) expectFrame(p);
  EXPECT_TRUE(hasWarning(*r, "tangent frame made up"));
}

TEST(GltfNormalMaps, ScaleSlotsAndBadInput) {
  TempDir d;
  Result<Scene> r = loadJson(d, normalMappedQuad(d, {{"scale", -2.5}}));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).normalScale, -2.5f);
  const Texture& t = r->textures.at(size_t(r->materials[0].normalTexture));
  EXPECT_EQ(t.texels, (std::vector<unsigned char>{100, 150, 250, 255, 101, 150, 250, 255, 100, 151, 250, 255, 101, 151,
                                                  250, 255}));
  r = loadJson(d, normalMappedQuad(d, {{"scale", 1e30}}));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).normalScale, 1.0f);
  EXPECT_TRUE(hasWarning(*r, "normalTexture.scale is not finite or beyond 1e6"));
  // A texture coordinate set beyond TEXCOORD_1: ignored with a warning, and no tangents are made.
  r = loadJson(d, normalMappedQuad(d, {{"texCoord", 2}}));
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).normalTexture, -1);
  EXPECT_TRUE(r->primitives.at(0).tangents.empty());
  EXPECT_TRUE(hasWarning(*r, "normalTexture uses TEXCOORD_2"));
  // TEXCOORD_1 on a primitive that has none: TEXCOORD_0 is read instead (a warning), tangents along it.
  r = loadJson(d, normalMappedQuad(d, {{"texCoord", 1}}));
  ASSERT_TRUE(r) << r.error();
  EXPECT_GE(r->materials.at(0).normalTexture, 0);
  EXPECT_EQ(r->materials[0].normalSet, 1);
  EXPECT_TRUE(r->primitives.at(0).uv1.empty());
  expectFrame(r->primitives[0]);
  EXPECT_TRUE(hasWarning(*r, "1 primitive instance(s) without TEXCOORD_1, which their material's textures name"));
  expectJsonFails(normalMappedQuad(d, {{"index", 7}}), "material 0 normalTexture refers to texture 7");
  // TANGENT accessors: format, count and bounds (the same checks as every accessor).
  json j = normalMappedQuad(d);
  j["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = 0;  // POSITION's VEC3
  expectJsonFails(j, "TANGENT accessor 0 has an unsupported format");
  j["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = 3;
  j["accessors"].push_back({{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}});
  expectJsonFails(j, "TANGENT has 3 elements but POSITION has 4");
  j["accessors"][3]["count"] = 4;  // 64 bytes in a 48-byte view
  expectJsonFails(j, "accessor 3 reads past the end of bufferView 0");
  // With normal maps off, TANGENT is not even read (but still bounds-checked with the rest).
  j["accessors"][3]["count"] = 3;
  r = loadJson(d, j, {}, "model.gltf", SceneContent{false, false});
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->primitives.at(0).tangents.empty());
  // A bad normal map image fails the load with normal maps on only.
  j = normalMappedQuad(d);
  j["images"][0] = {{"uri", "missing.png"}};
  expectJsonFails(j, "image 0 'missing.png' is not loaded");
  EXPECT_TRUE(loadJson(d, j, {}, "model.gltf", SceneContent{false, false}));
}

TEST(GltfTextureTransform, ParsedOnEverySlot) {
  TempDir d;
  json j = normalMappedQuad(d);
  const json transform = {{"offset", {0.25, -0.5}}, {"rotation", 0.5}, {"scale", {2.0, 3.0}}};
  j["materials"][0]["normalTexture"]["extensions"] = {{"KHR_texture_transform", transform}};
  j["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {
      {"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}};
  j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {
      {"index", 0}, {"extensions", {{"KHR_texture_transform", {{"scale", {4.0, 4.0}}}}}}};
  j["extensionsUsed"] = {"KHR_texture_transform"};
  j["extensionsRequired"] = {"KHR_texture_transform"};
  Result<Scene> r = loadJson(d, j, {}, "model.gltf", SceneContent{true, true});
  ASSERT_TRUE(r) << r.error();
  const Material& m = r->materials.at(0);
  // T x R x S with R = (cos, sin; -sin, cos), as the extension's specification writes it.
  const float c = std::cos(0.5f), s = std::sin(0.5f);
  for (const UvTransform& t : {m.normalUv, m.roughnessUv}) {
    EXPECT_NEAR(glm::distance(t.row0, glm::vec3(2 * c, 3 * s, 0.25f)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::distance(t.row1, glm::vec3(-2 * s, 3 * c, -0.5f)), 0.0f, 1e-6f);
  }
  EXPECT_EQ(m.baseColorUv.row0, glm::vec3(4, 0, 0));
  EXPECT_EQ(m.baseColorUv.row1, glm::vec3(0, 4, 0));
  EXPECT_NEAR(glm::distance(m.normalUv.apply({1, 0}), glm::vec2(2 * c + 0.25f, -2 * s - 0.5f)), 0.0f, 1e-6f);
  // The normal texture's frame turns with its coordinates: dp/du' for u' rotated by 0.5 rad is +x turned
  // by -0.5 rad about +z (the quad's normal) ... here a rotation and a non-uniform scale: check against
  // (dp/du, dp/dv) A^-1 directly.
  const glm::dmat2 a(2 * c, -2 * s, 3 * s, 3 * c);  // columns: (a00, a10), (a01, a11)
  const glm::dmat2 inv = glm::inverse(a);
  const glm::dvec3 tu = glm::normalize(inv[0][0] * glm::dvec3(1, 0, 0) + inv[0][1] * glm::dvec3(0, 1, 0));
  for (const glm::vec4& t : r->primitives.at(0).tangents)
    EXPECT_NEAR(glm::distance(glm::dvec3(glm::vec3(t)), tu), 0.0, 1e-5);
  // A texCoord override to a set beyond TEXCOORD_1 ignores the texture; malformed values ignore the transform.
  j["materials"][0]["normalTexture"]["extensions"]["KHR_texture_transform"]["texCoord"] = 2;
  j["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"]["extensions"]["KHR_texture_transform"]
   ["scale"] = {1.0};
  r = loadJson(d, j, {}, "model.gltf", SceneContent{true, true});
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).normalTexture, -1);
  EXPECT_TRUE(hasWarning(*r, "normalTexture uses TEXCOORD_2"));
  EXPECT_TRUE(r->materials[0].roughnessUv.identity());
  EXPECT_TRUE(hasWarning(*r, "metallicRoughnessTexture KHR_texture_transform scale is not two numbers, ignored"));
  for (const json& bad : {json{{"rotation", "x"}}, json{{"offset", {1e300, 0}}}, json("no")}) {
    j["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"]["extensions"]["KHR_texture_transform"] = bad;
    r = loadJson(d, j);
    ASSERT_TRUE(r) << r.error();
    EXPECT_TRUE(r->materials.at(0).roughnessUv.identity()) << bad.dump();
  }
}

TEST(GltfExtensions, OnlyTheSupportedOnesMayBeRequired) {
  json j = quadGltf();
  j["extensionsRequired"] = {"KHR_mesh_quantization", "KHR_texture_transform", "KHR_materials_pbrSpecularGlossiness",
                             "KHR_draco_mesh_compression", "EXT_meshopt_compression"};
  TempDir d;
  EXPECT_TRUE(loadJson(d, j));
  j["extensionsRequired"].push_back("KHR_materials_volume");
  expectJsonFails(j, "requires the unsupported extension 'KHR_materials_volume'");
  j["extensionsRequired"] = json::array();
  j["extensionsUsed"] = {"KHR_materials_emissive_strength"};  // used, not required: ignored
  EXPECT_TRUE(loadJson(d, j));
}

// KHR_mesh_quantization: the quad as SHORT positions (half size, under a node scale of 2), BYTE normals and
// tangents, UNSIGNED_BYTE (not normalized) and SHORT (normalized) texture coordinates.
TEST(GltfQuantization, AttributesAreDequantized) {
  TempDir d;
  Bytes bin;
  append(bin, std::vector<int16_t>{0, 0, 0, 0, 16384, 0, 0, 0, 16384, 16384, 0, 0, 0, 16384, 0, 0});  // 0..31
  append(bin, std::vector<int8_t>{0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0});           // 32..47
  append(bin, std::vector<int8_t>{127, 0, 0, 127, 127, 0, 0, 127, 127, 0, 0, 127, 127, 0, 0, 127});   // 48..63
  append(bin, std::vector<uint8_t>{0, 0, 1, 0, 1, 1, 0, 1});                                          // 64..71
  append(bin, std::vector<uint16_t>{0, 1, 2, 0, 2, 3});                                               // 72..83
  append(bin, std::vector<int16_t>{0, 0, 32767, 0, 32767, 32767, 0, 32767});                          // 84..99
  json j = normalMappedQuad(d);
  j["extensionsUsed"] = {"KHR_mesh_quantization"};
  j["extensionsRequired"] = {"KHR_mesh_quantization"};
  j["nodes"][0]["scale"] = {2, 2, 2};
  j["buffers"][0] = {{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}};
  j["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 32}, {"byteStride", 8}},
                      {{"buffer", 0}, {"byteOffset", 32}, {"byteLength", 16}, {"byteStride", 4}},
                      {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 16}},
                      {{"buffer", 0}, {"byteOffset", 64}, {"byteLength", 8}},
                      {{"buffer", 0}, {"byteOffset", 72}, {"byteLength", 12}},
                      {{"buffer", 0}, {"byteOffset", 84}, {"byteLength", 16}}};
  j["accessors"] = {{{"bufferView", 0}, {"componentType", 5122}, {"normalized", true}, {"count", 4}, {"type", "VEC3"}},
                    {{"bufferView", 1}, {"componentType", 5120}, {"normalized", true}, {"count", 4}, {"type", "VEC3"}},
                    {{"bufferView", 2}, {"componentType", 5120}, {"normalized", true}, {"count", 4}, {"type", "VEC4"}},
                    {{"bufferView", 3}, {"componentType", 5121}, {"count", 4}, {"type", "VEC2"}},
                    {{"bufferView", 4}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}},
                    {{"bufferView", 5}, {"componentType", 5122}, {"normalized", true}, {"count", 4}, {"type", "VEC2"}}};
  j["meshes"][0]["primitives"][0]["attributes"] = {{"POSITION", 0}, {"NORMAL", 1}, {"TANGENT", 2}, {"TEXCOORD_0", 3}};
  j["meshes"][0]["primitives"][0]["indices"] = 4;
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  const Primitive& p = r->primitives.at(0);
  ASSERT_EQ(p.vertices.size(), 4u);
  const float h = 2.0f * 16384.0f / 32767.0f;  // SHORT normalized, then the node scale
  const glm::vec3 expected[4] = {{0, 0, 0}, {h, 0, 0}, {h, h, 0}, {0, h, 0}};
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(glm::distance(p.vertices[i].position, expected[i]), 0.0f, 1e-6f) << i;
    EXPECT_EQ(p.vertices[i].normal, glm::vec3(0, 0, 1));
    EXPECT_EQ(p.vertices[i].uv, glm::vec2(expected[i] / h));
    EXPECT_EQ(p.tangents.at(i), glm::vec4(1, 0, 0, 1));
  }
  EXPECT_TRUE(r->warnings.empty()) << r->warnings[0];
  j["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 5;
  r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  for (size_t i = 0; i < 4; ++i) EXPECT_EQ(r->primitives.at(0).vertices[i].uv, glm::vec2(expected[i] / h));
  // Without the extension declared, quantized attributes are refused, naming it.
  j.erase("extensionsUsed");
  j.erase("extensionsRequired");
  expectJsonFails(j, "quantized attributes need KHR_mesh_quantization");
  // Normals must be normalized even with it.
  j["extensionsUsed"] = {"KHR_mesh_quantization"};
  j["accessors"][1]["normalized"] = false;
  expectJsonFails(j, "NORMAL accessor 1 has an unsupported format");
}

TEST(GltfBaseColor, FactorAndTextureOnlyForTheTint) {
  TempDir d;
  std::vector<unsigned char> grey = {0, 64, 128, 255};
  writeImageFile(d / "grey.png", 2, 2, 1, OIIO::TypeDesc::UINT8, grey.data());
  json j = quadGltf();
  j["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"] = {0.5, 2.0, -1.0, 1.0};
  j["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  j["textures"] = {{{"source", 0}}};
  j["images"] = {{{"uri", "grey.png"}}};
  Result<Scene> r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).baseColorFactor, glm::vec4(1.0f));  // not loaded without the tint
  EXPECT_TRUE(r->textures.empty());
  r = loadJson(d, j, {}, "model.gltf", SceneContent{false, true});
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).baseColorFactor, glm::vec4(0.5f, 1.0f, 0.0f, 1.0f));
  EXPECT_TRUE(hasWarning(*r, "baseColorFactor is outside [0, 1], clamped"));
  const Texture& t = r->textures.at(0);
  EXPECT_TRUE(t.srgb);
  EXPECT_EQ(t.texels, (std::vector<unsigned char>{0, 0, 0, 255, 64, 64, 64, 255, 128, 128, 128, 255, 255, 255, 255,
                                                  255}));  // grey to RGB, opaque
}

// ---------------------------------------------------------------- fuzzing

void flipBits(Bytes& b, std::mt19937& rng, size_t from, size_t to) {
  int flips = 1 + int(rng() % 8);
  for (int k = 0; k < flips; ++k) b[from + rng() % (to - from)] ^= uint8_t(1u << (rng() % 8));
}

TEST(GltfFuzz, BitFlippedGlb) {
  std::mt19937 rng(20240611);
  TempDir d;
  Bytes png = roughnessPng(d);
  std::vector<Bytes> seeds = {readBytes(kGood + "Box/glTF-Binary/Box.glb"),
                              readBytes(kGood + "BoxTextured/glTF-Binary/BoxTextured.glb"), roughnessGlb(png)};
  int loaded = 0, cases = 0;
  for (const Bytes& seed : seeds) {
    ASSERT_FALSE(seed.empty());
    for (int i = 0; i < 150; ++i, ++cases) {
      Bytes b = seed;
      bool tail = i % 2 && b.size() > 400;  // half the cases hit the data after the JSON
      flipBits(b, rng, tail ? b.size() - std::min<size_t>(b.size() - 20, 400) : 0, b.size());
      writeBytes(d / "f.glb", b);
      loaded += loadsCleanlyOrFails(d / "f.glb");
    }
  }
  EXPECT_GT(loaded, 0);
  EXPECT_LT(loaded, cases);
}

TEST(GltfFuzz, BitFlippedGltfAndBin) {
  std::mt19937 rng(7);
  TempDir d;
  Bytes text = readBytes(kGood + "Box/glTF/Box.gltf"), bin = readBytes(kGood + "Box/glTF/Box0.bin");
  for (int i = 0; i < 300; ++i) {
    Bytes t = text, b = bin;
    if (i % 3) flipBits(t, rng, 0, t.size());
    else flipBits(b, rng, 0, b.size());
    writeBytes(d / "Box.gltf", t);
    writeBytes(d / "Box0.bin", b);
    loadsCleanlyOrFails(d / "Box.gltf");
  }
}

// Replaces random numbers in the document with extreme values and drops random members.
void mutate(json& j, std::mt19937& rng) {
  static const json extremes[] = {-1,
                                  0,
                                  1,
                                  2,
                                  3,
                                  4,
                                  255,
                                  65535,
                                  2147483647,
                                  2147483648ull,
                                  4294967296ull,
                                  4294967297ull,
                                  9007199254740992ull,
                                  9223372036854775808ull,
                                  18446744073709551615ull,
                                  -2147483648ll,
                                  1e39,
                                  -1e39,
                                  1e-39,
                                  0.5,
                                  5120,
                                  5126,
                                  5127};
  std::vector<json*> numbers, objects;
  std::function<void(json&)> walk = [&](json& v) {
    if (v.is_number()) numbers.push_back(&v);
    if (v.is_object()) objects.push_back(&v);
    if (v.is_structured())
      for (json& c : v) walk(c);
  };
  walk(j);
  int edits = 1 + int(rng() % 3);
  for (int k = 0; k < edits; ++k) {
    if (rng() % 5 == 0 && !objects.empty()) {
      json& o = *objects[rng() % objects.size()];
      if (!o.empty()) o.erase(std::next(o.begin(), long(rng() % o.size())));
      return;  // pointers may dangle now
    }
    if (!numbers.empty()) *numbers[rng() % numbers.size()] = extremes[rng() % std::size(extremes)];
  }
}

TEST(GltfFuzz, MutatedJsonValues) {
  std::mt19937 rng(99);
  TempDir d;
  writeBytes(d / "r.png", roughnessPng(d));
  fs::copy_file(kGood + "Box/glTF/Box0.bin", d / "Box0.bin");
  json box = json::parse(readBytes(kGood + "Box/glTF/Box.gltf"));
  MeshData sparseish = quadData();
  sparseish.nrm = {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1};
  std::vector<json> seeds = {quadGltf(), texturedQuad({{"uri", "r.png"}}, {{"wrapS", 33071}}), box, meshGltf(sparseish),
                             chain(5)};
  for (int i = 0; i < 600; ++i) {
    json j = seeds[size_t(i) % seeds.size()];
    mutate(j, rng);
    save(d, j, "m.gltf");
    loadsCleanlyOrFails(d / "m.gltf");
  }
}

// ---------------------------------------------------------------- TEXCOORD_1, spec-gloss, Draco, meshopt

namespace ta = testassets;

// A PNG in a data: URI (w x h, `channels` 8-bit channels).
std::string pngUri(const TempDir& d, int w, int h, int channels, const std::vector<uint8_t>& texels) {
  return "data:image/png;base64," + base64(ta::pngBytes(d / "scratch.png", w, h, channels, texels));
}

// The test sphere's material: roughness on `roughnessSet`, a normal map whose transform overrides its set to
// `normalSet`, base colour on set 0; three 2 x 2 images.
json threeSlotMaterial(const TempDir& d, json& doc, int roughnessSet, int normalSet) {
  doc["images"] = {{{"uri", pngUri(d, 2, 2, 3, {0, 40, 0, 0, 200, 0, 0, 90, 0, 0, 250, 0})}},
                   {{"uri", pngUri(d, 2, 2, 3, {120, 128, 255, 128, 140, 255, 128, 128, 255, 140, 120, 250})}},
                   {{"uri", pngUri(d, 2, 2, 3, {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255})}}};
  doc["textures"] = {{{"source", 0}}, {{"source", 1}}, {{"source", 2}}};
  json m = {{"pbrMetallicRoughness",
             {{"roughnessFactor", 0.75},
              {"metallicRoughnessTexture", {{"index", 0}, {"texCoord", roughnessSet}}},
              {"baseColorTexture", {{"index", 2}}}}},
            {"normalTexture", {{"index", 1}, {"extensions", {{"KHR_texture_transform", {{"texCoord", normalSet}}}}}}}};
  return m;
}

ta::Gltf sphereWithSlots(const TempDir& d, bool uv1, int roughnessSet, int normalSet) {
  const ta::Mesh mesh = ta::sphere(12, 6);
  ta::Gltf g = ta::plainGltf(mesh, uv1, json::object());
  g.doc["materials"][0] = threeSlotMaterial(d, g.doc, roughnessSet, normalSet);
  return g;
}

Result<Scene> loadGlb(const TempDir& d, const Bytes& glb, const SceneContent& content = {true, true},
                      const GltfLimits& limits = {}, const std::string& name = "model.glb") {
  writeBytes(d / name, glb);
  std::vector<std::string> opened;
  Result<Scene> r = loadGltf(d / name, limits, &opened, content);
  expectConfined(opened, d / name);
  return r;
}

// TEXCOORD_1 = (3, 2) x TEXCOORD_0 at every vertex of the test sphere.
void expectSecondSet(const Primitive& p, float tolerance) {
  ASSERT_EQ(p.uv1.size(), p.vertices.size());
  for (size_t i = 0; i < p.vertices.size(); ++i)
    ASSERT_NEAR(glm::distance(p.uv1[i], glm::vec2(3, 2) * p.vertices[i].uv), 0.0f, tolerance) << i;
}

TEST(GltfTexCoord1, EachSlotReadsTheSetItNames) {
  TempDir d;
  Result<Scene> r = loadGlb(d, sphereWithSlots(d, true, 1, 1).glb());
  ASSERT_TRUE(r) << r.error();
  expectSane(*r);
  const Material& m = r->materials.at(0);
  EXPECT_EQ(m.roughnessSet, 1);
  EXPECT_EQ(m.normalSet, 1);  // from KHR_texture_transform's texCoord override
  EXPECT_EQ(m.baseColorSet, 0);
  EXPECT_TRUE(m.readsUv1());
  ASSERT_EQ(r->primitives.size(), 1u);
  expectSecondSet(r->primitives[0], 0.0f);
  expectFrame(r->primitives[0]);
  // The tangents follow the normal map's set: TEXCOORD_1 = (3u, 2v) runs the same way as TEXCOORD_0, so
  // the frames match those of a file whose normal map reads set 0; a set 1 of (v, u) turns them.
  Result<Scene> zero = loadGlb(d, sphereWithSlots(d, true, 1, 0).glb());
  ASSERT_TRUE(zero) << zero.error();
  ASSERT_EQ(zero->primitives.at(0).tangents.size(), r->primitives[0].tangents.size());
  for (size_t i = 0; i < r->primitives[0].tangents.size(); ++i)
    EXPECT_NEAR(glm::dot(glm::vec3(r->primitives[0].tangents[i]), glm::vec3(zero->primitives[0].tangents[i])), 1.0f,
                1e-4f)
        << i;
  ta::Gltf swapped = sphereWithSlots(d, true, 0, 1);
  const ta::Mesh mesh = ta::sphere(12, 6);
  std::vector<float> vu(mesh.uv0.size());
  for (size_t i = 0; i + 1 < vu.size(); i += 2) vu[i] = mesh.uv0[i + 1], vu[i + 1] = mesh.uv0[i];
  std::memcpy(&swapped.bin[size_t(swapped.doc["bufferViews"][3]["byteOffset"])], vu.data(), vu.size() * 4);
  Result<Scene> turned = loadGlb(d, swapped.glb());
  ASSERT_TRUE(turned) << turned.error();
  expectFrame(turned->primitives.at(0));
  size_t across = 0;
  for (size_t i = 0; i < turned->primitives[0].tangents.size() && i < zero->primitives[0].tangents.size(); ++i)
    across += std::abs(glm::dot(glm::vec3(turned->primitives[0].tangents[i]),
                                glm::vec3(zero->primitives[0].tangents[i]))) < 0.1f;
  EXPECT_GT(across, turned->primitives[0].tangents.size() / 2);
}

TEST(GltfTexCoord1, HeldOnlyWhereATextureReadsIt) {
  TempDir d;
  // Every texture on set 0: the file's TEXCOORD_1 is not read.
  Result<Scene> r = loadGlb(d, sphereWithSlots(d, true, 0, 0).glb());
  ASSERT_TRUE(r) << r.error();
  EXPECT_FALSE(r->materials.at(0).readsUv1());
  EXPECT_TRUE(r->primitives.at(0).uv1.empty());
  // Only the normal map on set 1, loaded without normal maps: not read either; with them: read.
  r = loadGlb(d, sphereWithSlots(d, true, 0, 1).glb(), SceneContent{false, true});
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->primitives.at(0).uv1.empty());
  r = loadGlb(d, sphereWithSlots(d, true, 0, 1).glb(), SceneContent{true, false});
  ASSERT_TRUE(r) << r.error();
  expectSecondSet(r->primitives.at(0), 0.0f);
  // The base colour on set 1: read for the tint only.
  ta::Gltf g = sphereWithSlots(d, true, 0, 0);
  g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"]["texCoord"] = 1;
  r = loadGlb(d, g.glb(), SceneContent{false, false});
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->primitives.at(0).uv1.empty());
  r = loadGlb(d, g.glb(), SceneContent{false, true});
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).baseColorSet, 1);
  expectSecondSet(r->primitives.at(0), 0.0f);
  // A texture whose image has no source keeps nothing on set 1.
  g = sphereWithSlots(d, true, 1, 0);
  g.doc["textures"][0] = json::object();
  r = loadGlb(d, g.glb(), SceneContent{false, false});
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).roughnessTexture, -1);
  EXPECT_TRUE(r->primitives.at(0).uv1.empty());
}

TEST(GltfTexCoord1, AccessorsAreCheckedLikeTheOthers) {
  TempDir d;
  ta::Gltf g = sphereWithSlots(d, true, 1, 0);
  json& accessor = g.doc["accessors"][3];  // TEXCOORD_1
  accessor["count"] = int(accessor["count"]) - 1;
  std::string path = d / "model.glb";
  expectFailure(loadGlb(d, g.glb()), path, "TEXCOORD_1 has 90 elements but POSITION has 91");
  accessor["count"] = 91;
  accessor["componentType"] = 5125;  // unsigned int
  expectFailure(loadGlb(d, g.glb()), path, "TEXCOORD_1 accessor 3 has an unsupported format");
  accessor["componentType"] = 5121;  // unsigned byte, not normalized: needs KHR_mesh_quantization
  expectFailure(loadGlb(d, g.glb()), path, "KHR_mesh_quantization");
  // Non-finite coordinates are repaired like TEXCOORD_0's.
  accessor["componentType"] = 5126;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&g.bin[size_t(g.doc["bufferViews"][3]["byteOffset"]) + 8], &nan, 4);
  Result<Scene> r = loadGlb(d, g.glb());
  ASSERT_TRUE(r) << r.error();
  for (const glm::vec2& uv : r->primitives.at(0).uv1) ASSERT_TRUE(std::isfinite(uv.x) && std::isfinite(uv.y));
  EXPECT_TRUE(hasWarning(*r, "1 non-finite texture coordinate(s) set to 0"));
}

// KHR_materials_pbrSpecularGlossiness: t = 1 - glossinessFactor x A, base colour = diffuseFactor x diffuse.
json specGloss(const TempDir& d, json& doc, const json& extra = json::object()) {
  doc["images"] = {{{"uri", pngUri(d, 2, 1, 4, {9, 9, 9, 0, 9, 9, 9, 255})}},
                   {{"uri", pngUri(d, 1, 1, 3, {200, 100, 50})}},
                   {{"uri", "metal-rough-never-read.png"}}};
  doc["textures"] = {{{"source", 0}}, {{"source", 1}}, {{"source", 2}}};
  json sg = {{"glossinessFactor", 0.8},
             {"specularGlossinessTexture", {{"index", 0}}},
             {"diffuseFactor", {0.5, 1.0, 1.0, 1.0}},
             {"diffuseTexture", {{"index", 1}}}};
  sg.update(extra);
  return {
      {"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 2}}}, {"baseColorTexture", {{"index", 2}}}}},
      {"extensions", {{"KHR_materials_pbrSpecularGlossiness", sg}}}};
}

TEST(GltfSpecGloss, RoughnessIsOneMinusGlossiness) {
  TempDir d;
  json j = quadGltf();
  j["materials"][0] = specGloss(d, j);
  j["extensionsUsed"] = j["extensionsRequired"] = {"KHR_materials_pbrSpecularGlossiness"};
  Result<Scene> r = loadJson(d, j, {}, "model.gltf", SceneContent{true, true});
  ASSERT_TRUE(r) << r.error();  // the metallicRoughness image (a missing file) is never opened
  const Material& m = r->materials.at(0);
  ASSERT_GE(m.roughnessTexture, 0);
  const Texture& t = r->textures.at(size_t(m.roughnessTexture));
  EXPECT_EQ(t.channels, 1);
  EXPECT_EQ(t.texels, (std::vector<unsigned char>{255, 0}));  // 255 - A
  // t = offset + factor x texel: A = 0 gives 1, A = 255 gives 1 - 0.8.
  EXPECT_NEAR(m.roughnessOffset + m.roughnessFactor * 1.0f, 1.0f, 1e-6f);
  EXPECT_NEAR(m.roughnessOffset + m.roughnessFactor * 0.0f, 0.2f, 1e-6f);
  EXPECT_EQ(m.baseColorFactor, glm::vec4(0.5f, 1.0f, 1.0f, 1.0f));
  ASSERT_GE(m.baseColorTexture, 0);
  EXPECT_EQ(r->textures.at(size_t(m.baseColorTexture)).texels, (std::vector<unsigned char>{200, 100, 50, 255}));
  // Without the texture: t = 1 - glossinessFactor; without the extension's values: glossiness 1, diffuse 1.
  j["materials"][0] = specGloss(d, j, {{"specularGlossinessTexture", nullptr}, {"glossinessFactor", 0.3}});
  j["materials"][0]["extensions"]["KHR_materials_pbrSpecularGlossiness"].erase("specularGlossinessTexture");
  r = loadJson(d, j, {}, "model.gltf", SceneContent{false, false});
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).roughnessTexture, -1);
  EXPECT_NEAR(r->materials[0].roughnessFactor, 0.7f, 1e-6f);
  EXPECT_EQ(r->materials[0].roughnessOffset, 0.0f);
  j["materials"][0] = {{"extensions", {{"KHR_materials_pbrSpecularGlossiness", json::object()}}}};
  r = loadJson(d, j, {}, "model.gltf", SceneContent{true, true});
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).roughnessFactor, 0.0f);
  EXPECT_EQ(r->materials[0].baseColorFactor, glm::vec4(1.0f));
}

TEST(GltfSpecGloss, BadValues) {
  TempDir d;
  json j = quadGltf();
  j["materials"][0] = specGloss(d, j, {{"glossinessFactor", 2.5}, {"diffuseFactor", {0.5, "x", 1, 1}}});
  Result<Scene> r = loadJson(d, j, {}, "model.gltf", SceneContent{true, true});
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(hasWarning(*r, "material 0 glossinessFactor is outside [0, 1], clamped"));
  EXPECT_TRUE(hasWarning(*r, "material 0 diffuseFactor is not 4 numbers"));
  EXPECT_EQ(r->materials.at(0).roughnessFactor, 1.0f);
  EXPECT_EQ(r->materials[0].baseColorFactor, glm::vec4(1.0f));
  j["materials"][0] = specGloss(d, j, {{"specularGlossinessTexture", {{"index", 9}}}});
  expectJsonFails(j, "material 0 specularGlossinessTexture refers to texture 9");
  j["materials"][0] = specGloss(d, j, {{"diffuseTexture", {{"index", "1"}}}});
  TempDir e;
  r = loadJson(e, j, {}, "model.gltf", SceneContent{false, true});
  expectFailure(r, e / "model.gltf", "material 0 diffuseTexture is not a textureInfo with an index");
  // An integer tinygltf would cut to 32 bits is refused before it is read.
  j["materials"][0] = specGloss(d, j, {{"specularGlossinessTexture", {{"index", 4294967296}}}});
  expectJsonFails(j, "KHR_materials_pbrSpecularGlossiness has an integer beyond 2^31 - 1");
  // A glossiness texture on TEXCOORD_1 of a primitive without it reads TEXCOORD_0 (a warning).
  j["materials"][0] = specGloss(d, j, {{"specularGlossinessTexture", {{"index", 0}, {"texCoord", 1}}}});
  r = loadJson(d, j);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->materials.at(0).roughnessSet, 1);
  EXPECT_TRUE(hasWarning(*r, "without TEXCOORD_1"));
}

// The Draco sphere against the plain one: the same surface within Draco's quantisation.
void expectSphere(const Scene& s, size_t triangles, float positionTolerance, float normalTolerance) {
  size_t n = 0;
  for (const Primitive& p : s.primitives) {
    n += p.indices.size() / 3;
    for (const Vertex& v : p.vertices) {
      ASSERT_NEAR(glm::length(v.position), 1.0f, positionTolerance);
      ASSERT_NEAR(glm::distance(v.normal, glm::normalize(v.position)), 0.0f, normalTolerance);
    }
  }
  EXPECT_EQ(n, triangles);
  EXPECT_NEAR(s.radius, 1.0f, positionTolerance);
}

json uv1RoughnessMaterial(const TempDir& d, json& doc) {
  doc["images"] = {{{"uri", pngUri(d, 2, 2, 3, {0, 40, 0, 0, 200, 0, 0, 90, 0, 0, 250, 0})}}};
  doc["textures"] = {{{"source", 0}}};
  return {{"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}, {"texCoord", 1}}}}}};
}

TEST(GltfDraco, DecodesTheStream) {
  TempDir d;
  const ta::Mesh mesh = ta::sphere(16, 8);
  ta::Gltf g = ta::dracoGltf(mesh, true, json::object());
  ASSERT_FALSE(g.bin.empty());
  g.doc["materials"][0] = uv1RoughnessMaterial(d, g.doc);
  Result<Scene> r = loadGlb(d, g.glb());
  ASSERT_TRUE(r) << r.error();
  expectSane(*r);
  expectSphere(*r, mesh.indices.size() / 3, 2e-4f, 5e-3f);
  expectSecondSet(r->primitives.at(0), 2e-3f);
  // Not required, only used: still decoded (there is no uncompressed data to fall back to).
  g.doc["extensionsRequired"] = json::array();
  ASSERT_TRUE(loadGlb(d, g.glb()));
  // The stream holds TEXCOORD_1 but the primitive does not list it (as COLLADA2GLTF's Box does with
  // TEXCOORD_0): not read, and the set-1 texture reads TEXCOORD_0.
  g.doc["meshes"][0]["primitives"][0]["attributes"].erase("TEXCOORD_1");
  r = loadGlb(d, g.glb());
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->primitives.at(0).uv1.empty());
  EXPECT_TRUE(hasWarning(*r, "without TEXCOORD_1"));
}

TEST(GltfDraco, BrokenStreamsAndLyingCountsAreRefused) {
  TempDir d;
  const ta::Mesh mesh = ta::sphere(16, 8);
  const ta::Gltf good = ta::dracoGltf(mesh, false, json::object());
  const std::string path = d / "model.glb";
  auto fails = [&](const ta::Gltf& g, const std::string& mentions) {
    SCOPED_TRACE(mentions);
    expectFailure(loadGlb(d, g.glb()), path, mentions);
  };
  ta::Gltf g = good;
  g.doc["bufferViews"][0]["byteLength"] = good.bin.size() / 2;  // truncated stream
  fails(g, "KHR_draco_mesh_compression stream (bufferView 0) cannot be decoded");
  g.doc["bufferViews"][0]["byteLength"] = 3;
  fails(g, "is not a Draco stream");
  g = good;
  g.doc["accessors"][0]["count"] = int(good.doc["accessors"][0]["count"]) + 1;  // a lying POSITION count
  fails(g, "points but the POSITION accessor has");
  g = good;
  g.doc["accessors"][1]["count"] = int(good.doc["accessors"][1]["count"]) - 1;
  fails(g, "points but the NORMAL accessor has");
  g = good;
  g.doc["accessors"][3]["count"] = int(good.doc["accessors"][3]["count"]) + 3;  // indices
  fails(g, "indices but the indices accessor has");
  g = good;
  g.doc["accessors"][2]["type"] = "VEC3";  // TEXCOORD_0 decodes 2 components
  fails(g, "TEXCOORD_0 decodes 2 component(s) per point, its accessor has 3");
  g = good;
  g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["attributes"]["NORMAL"] = 17;
  fails(g, "names Draco attribute 17, which the stream does not hold");
  g = good;
  g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = 5;
  fails(g, "bufferView 5 does not exist");
  g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"] = {{"bufferView", 0}};
  fails(g, "KHR_draco_mesh_compression.attributes is not an object");
  g = good;
  g.doc["meshes"][0]["primitives"][0]["mode"] = 5;
  fails(g, "KHR_draco_mesh_compression on a primitive of mode 5");
  g.doc["meshes"][0]["primitives"][0]["mode"] = 4;
  g.doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = 4294967296;
  fails(g, "KHR_draco_mesh_compression has an integer beyond 2^31 - 1");
}

TEST(GltfDraco, CorruptStreamsNeverCrash) {
  TempDir d;
  const ta::Gltf good = ta::dracoGltf(ta::sphere(8, 4), true, json::object());
  const Bytes glb = good.glb();
  const size_t start = glb.size() - good.bin.size();  // the stream, in the BIN chunk
  std::mt19937 rng(7);
  for (int i = 0; i < 150; ++i) {
    Bytes b = glb;
    flipBits(b, rng, start, start + good.bin.size());
    writeBytes(d / "m.glb", b);
    loadsCleanlyOrFails(d / "m.glb");
  }
  // Cut short anywhere: refused (the stream's own lengths run past its end), never read past it.
  for (size_t cut = 0; cut < good.bin.size(); cut += 13) {
    ta::Gltf g = good;
    g.doc["bufferViews"][0]["byteLength"] = cut;
    writeBytes(d / "m.glb", g.glb());
    EXPECT_FALSE(loadsCleanlyOrFails(d / "m.glb")) << cut;
  }
}

// The meshopt sphere (two primitives: TRIANGLES and INDICES mode) against the plain one.
TEST(GltfMeshopt, DecodesEveryModeAndFilter) {
  TempDir d;
  const ta::Mesh mesh = ta::sphere(16, 8);
  ta::Gltf g = ta::meshoptGltf(mesh, true, json::object());
  g.doc["materials"][0] = uv1RoughnessMaterial(d, g.doc);
  std::vector<std::string> opened;
  writeBytes(d / "model.glb", g.glb());
  Result<Scene> r = loadGltf(d / "model.glb", {}, &opened);
  ASSERT_TRUE(r) << r.error();
  expectSane(*r);
  ASSERT_EQ(r->primitives.size(), 2u);
  // EXPONENTIAL with 15-bit mantissas, OCTAHEDRAL with 8 bits, UVs exact.
  expectSphere(*r, mesh.indices.size() / 3, 1e-4f, 2e-2f);
  for (const Primitive& p : r->primitives) expectSecondSet(p, 0.0f);
  EXPECT_EQ(opened, std::vector<std::string>{d / "model.glb"});
  // The same as a .gltf, the compressed data in a data: URI, the fallback buffer without one.
  json j = g.doc;
  j["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(g.bin);
  ASSERT_TRUE(loadJson(d, j));
  // With real fallback data (the extension used, not required), the compressed data is still what is read,
  // and the fallback file is never opened.
  j["buffers"][1]["uri"] = "fallback.bin";
  j["extensionsRequired"] = {"KHR_mesh_quantization"};
  opened.clear();
  std::string path = save(d, j);
  r = loadGltf(path, {}, &opened);
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(opened, std::vector<std::string>{path});
  expectSphere(*r, mesh.indices.size() / 3, 1e-4f, 2e-2f);
}

TEST(GltfMeshopt, ExtensionRulesAndBrokenDataAreRefused) {
  TempDir d;
  const ta::Gltf good = ta::meshoptGltf(ta::sphere(16, 8), false, json::object());
  const std::string path = d / "model.glb";
  auto fails = [&](const ta::Gltf& g, const std::string& mentions, const GltfLimits& limits = {}) {
    SCOPED_TRACE(mentions);
    expectFailure(loadGlb(d, g.glb(), {}, limits), path, mentions);
  };
  auto ext = [](ta::Gltf& g, int view) -> json& {
    return g.doc["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
  };
  ta::Gltf g = good;
  ext(g, 0)["byteLength"] = int(ext(g, 0)["byteLength"]) - 40;  // truncated
  fails(g, "bufferView 0 EXT_meshopt_compression data cannot be decoded");
  g = good;
  // A lying count, the view's length to match: four times the elements the data holds. (A few more than it
  // holds can decode, into elements of junk: the attribute codec has no count of its own.)
  ext(g, 2)["count"] = int(ext(g, 2)["count"]) * 4;
  g.doc["bufferViews"][2]["byteLength"] = int(ext(g, 2)["count"]) * 8;
  fails(g, "bufferView 2 EXT_meshopt_compression data cannot be decoded");
  g = good;
  ext(g, 3)["count"] = int(ext(g, 3)["count"]) + 3;  // TRIANGLES
  fails(g, "is not the bufferView's byteLength");
  g = good;
  ext(g, 0)["byteStride"] = 16;
  fails(g, "byteStride 16 is not the bufferView's 12");
  g = good;
  ext(g, 1)["filter"] = "OCTO";
  fails(g, "filter is not NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL");
  g = good;
  ext(g, 3)["filter"] = "EXPONENTIAL";
  fails(g, "a filter on indices");
  g = good;
  ext(g, 3)["mode"] = "STRIPS";
  fails(g, "mode is not ATTRIBUTES, TRIANGLES or INDICES");
  g = good;
  ext(g, 0)["byteOffset"] = g.bin.size();
  fails(g, "run past the end of buffer 0");
  g = good;
  ext(g, 0)["buffer"] = 1;
  fails(g, "reads buffer 1, a fallback buffer");
  g = good;
  g.doc["accessors"].push_back(
      {{"bufferView", g.doc["bufferViews"].size()}, {"componentType", 5126}, {"count", 1}, {"type", "SCALAR"}});
  g.doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 4}});
  fails(g, "reads fallback buffer 1, which holds no data, without EXT_meshopt_compression");
  g = good;
  ext(g, 0)["count"] = 4294967296;
  fails(g, "EXT_meshopt_compression has an integer beyond 2^31 - 1");
  // At most maxBufferBytes decoded in all, whatever the fallback buffer declares.
  GltfLimits small;
  small.maxBufferBytes = long(good.bin.size()) + 64;
  g = good;
  g.doc["buffers"][1]["byteLength"] = 100;
  fails(g, "decodes to more than " + std::to_string(small.maxBufferBytes) + " bytes (the limit)", small);
  g = good;
  ext(g, 0).erase("mode");
  fails(g, "mode is not ATTRIBUTES");
}

// The filters' values, read from the decoded model itself: QUATERNION (no scene reads rotations), EXPONENTIAL
// and OCTAHEDRAL (the sphere's positions and normals).
TEST(GltfMeshopt, FiltersDecodeTheirValues) {
  const ta::Mesh mesh = ta::sphere(4, 2);
  const Bytes glb = ta::meshoptGltf(mesh, false, json::object()).glb();
  uint32_t jsonLength = 0;
  std::memcpy(&jsonLength, glb.data() + 12, 4);
  gltf::JsonFacts facts;
  ASSERT_EQ(
      gltf::prescanJson(std::string_view(reinterpret_cast<const char*>(glb.data()) + 20, jsonLength), true, {}, &facts),
      "");
  EXPECT_EQ(facts.fallbackBuffers, std::vector<int>{1});
  const Bytes rewritten = gltf::replaceGlbJson(glb, facts.rewrittenJson);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromMemory(&model, &err, &warn, rewritten.data(), unsigned(rewritten.size()), ""))
      << err;
  ASSERT_EQ(gltf::decompressMeshopt(model, facts.fallbackBuffers, {}), "");
  ASSERT_EQ(gltf::validateStructure(model, {}), "");
  std::vector<float> q, p, n;
  ASSERT_EQ(gltf::readFloats(model, int(model.accessors.size()) - 1, &q), "");
  const std::vector<float> quats = {0, 0, 0, 1, 0, 0.70710678f, 0, 0.70710678f};
  ASSERT_EQ(q.size(), quats.size());
  for (size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(q[i], quats[i], 1e-3f) << i;
  ASSERT_EQ(gltf::readFloats(model, 0, &p), "");
  ASSERT_EQ(gltf::readFloats(model, 1, &n), "");
  ASSERT_EQ(p.size(), mesh.positions.size());
  for (size_t i = 0; i < p.size(); ++i) {
    EXPECT_NEAR(p[i], mesh.positions[i], 1e-4f) << i;
    EXPECT_NEAR(n[i], mesh.normals[i], 1e-2f) << i;
  }
}

TEST(GltfMeshopt, CorruptDataNeverCrashes) {
  TempDir d;
  const ta::Gltf good = ta::meshoptGltf(ta::sphere(8, 4), true, json::object());
  const Bytes glb = good.glb();
  const size_t start = glb.size() - good.bin.size();
  std::mt19937 rng(11);
  int loaded = 0;
  for (int i = 0; i < 150; ++i) {
    Bytes b = glb;
    flipBits(b, rng, start, glb.size());
    writeBytes(d / "m.glb", b);
    loaded += loadsCleanlyOrFails(d / "m.glb");
  }
  EXPECT_GT(loaded, 0);  // flips in vertex data decode to other vertices
}

}  // namespace
}  // namespace diffenv

// ---------------------------------------------------------------- cameras

namespace diffenv {
namespace {

TEST(GltfCameras, AreReadWithTheirNodeTransformsInSceneOrder) {
  TempDir dir;
  json j = quadGltf();
  // Node 1: a child of node 2 (translated +x 1), itself at z = 3 looking down -Z; node 3: turned 90 degrees
  // about +Y (looks down -X) from x = 4; node 2 holds the orthographic camera.
  j["nodes"] = R"([{"mesh": 0}, {"camera": 0, "translation": [0, 0, 3]},
                   {"camera": 2, "translation": [1, 0, 0], "children": [1], "name": "rig"},
                   {"camera": 1, "translation": [4, 0, 0], "rotation": [0, 0.7071067811865476, 0, 0.7071067811865476]}])"_json;
  j["scenes"][0]["nodes"] = {0, 2, 3};
  j["cameras"] = R"([{"type": "perspective", "name": "front", "perspective": {"yfov": 0.5, "znear": 0.1}},
                     {"type": "perspective", "perspective": {"yfov": 1.0, "znear": 0.1, "aspectRatio": 1.5}},
                     {"type": "orthographic", "orthographic": {"xmag": 2, "ymag": -1.5, "znear": 0.1, "zfar": 10}}])"_json;
  writeText(dir / "cams.gltf", j.dump());
  Result<Scene> r = loadGltf(dir / "cams.gltf");
  ASSERT_TRUE(r) << r.error();
  ASSERT_EQ(r->cameras.size(), 3u);
  const SceneCamera &rig = r->cameras[0], &front = r->cameras[1], &side = r->cameras[2];
  EXPECT_EQ(rig.name, "rig");  // no camera name: the node's
  EXPECT_TRUE(rig.orthographic);
  EXPECT_DOUBLE_EQ(rig.ymag, 1.5);
  EXPECT_EQ(front.name, "front");
  EXPECT_FALSE(front.orthographic);
  EXPECT_NEAR(front.yfovDeg, glm::degrees(0.5), 1e-12);
  EXPECT_NEAR(glm::length(front.eye - glm::dvec3(1, 0, 3)), 0.0, 1e-12);  // the parent's translation applied
  EXPECT_NEAR(glm::length(front.forward - glm::dvec3(0, 0, -1)), 0.0, 1e-12);
  EXPECT_EQ(side.name, "camera 1");
  EXPECT_NEAR(glm::length(side.forward - glm::dvec3(-1, 0, 0)), 0.0, 1e-9);
  EXPECT_NEAR(glm::length(side.up - glm::dvec3(0, 1, 0)), 0.0, 1e-9);
  // The files the loader read: the viewer watches them.
  ASSERT_EQ(r->sourceFiles.size(), 1u);
  EXPECT_EQ(r->sourceFiles[0], dir / "cams.gltf");
}

TEST(GltfCameras, ABadCameraIndexIsRefusedABadLensSkipped) {
  TempDir dir;
  json j = quadGltf();
  j["nodes"].push_back({{"camera", 2}});
  j["scenes"][0]["nodes"] = {0, 1};
  j["cameras"] = R"([{"type": "perspective", "perspective": {"yfov": 0.5, "znear": 0.1}}])"_json;
  writeText(dir / "bad.gltf", j.dump());
  expectFailure(loadGltf(dir / "bad.gltf"), dir / "bad.gltf", "node 1 refers to camera 2 (there are 1)");
  j["nodes"][1]["camera"] = -7;
  writeText(dir / "bad.gltf", j.dump());
  expectFailure(loadGltf(dir / "bad.gltf"), dir / "bad.gltf", "refers to camera -7");
  j["nodes"][1]["camera"] = 0;
  j["cameras"][0]["perspective"]["yfov"] = 4.0;  // more than pi: no view
  writeText(dir / "lens.gltf", j.dump());
  Result<Scene> r = loadGltf(dir / "lens.gltf");
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->cameras.empty());
  ASSERT_FALSE(r->warnings.empty());
  EXPECT_NE(r->warnings.back().find("camera 0 (node 1): yfov"), std::string::npos) << r->warnings.back();
  j["cameras"][0]["perspective"]["yfov"] = 0.5;
  j["nodes"][1]["scale"] = {0, 0, 0};
  writeText(dir / "flat.gltf", j.dump());
  r = loadGltf(dir / "flat.gltf");
  ASSERT_TRUE(r) << r.error();
  EXPECT_TRUE(r->cameras.empty());
  EXPECT_NE(r->warnings.back().find("degenerate node transform: camera skipped"), std::string::npos);
}

}  // namespace
}  // namespace diffenv

namespace diffenv {
namespace {

// What the viewer's file watch follows: the .gltf, its buffers and the images the shading opened, each once,
// canonical; not the images it left closed.
TEST(GltfLoader, SourceFilesAreTheFilesRead) {
  const std::string dir = fs::canonical(kGood + "Suzanne/glTF").string();
  Result<Scene> r = loadGltf(kGood + "Suzanne/glTF/Suzanne.gltf", {}, nullptr, SceneContent{false, false});
  ASSERT_TRUE(r) << r.error();
  std::vector<std::string> want{dir + "/Suzanne.gltf", dir + "/Suzanne.bin", dir + "/Suzanne_MetallicRoughness.png"};
  std::vector<std::string> got = r->sourceFiles;
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, want);
  r = loadGltf(kGood + "Suzanne/glTF/Suzanne.gltf", {}, nullptr, SceneContent{false, true});  // + the base colour
  ASSERT_TRUE(r) << r.error();
  EXPECT_EQ(r->sourceFiles.size(), 4u);
}

}  // namespace
}  // namespace diffenv
