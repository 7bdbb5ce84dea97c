// fuzz_gltf.cpp — libFuzzer target for the glTF loader: bytes -> model.gltf or model.glb in a private folder
// -> loadGltf with small limits. The first byte picks the format (bit 0: 1 = .glb); the rest is the file.
// The folder also holds b.bin (a quad: positions, normals, UVs, uint16 indices, sparse data) and t.png (4x4
// RGB), so URIs "b.bin" and "t.png" resolve, and ../b.bin, an outside copy, must never be opened.
// Checked on every input, beyond ASan/UBSan: no file outside the folder was opened; an error is one line
// naming the file; a loaded scene keeps the Scene contract (indices in range, finite unit normals, ...).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "renderer/io/gltf_loader.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

using namespace diffenv;

const unsigned char kPng[] = {
    0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48, 0x44, 0x52, 0x00, 0x00, 0x00,
    0x04, 0x00, 0x00, 0x00, 0x04, 0x08, 0x02, 0x00, 0x00, 0x00, 0x26, 0x93, 0x09, 0x29, 0x00, 0x00, 0x00, 0x35, 0x49,
    0x44, 0x41, 0x54, 0x78, 0xda, 0x63, 0x60, 0x30, 0xcd, 0x52, 0x8d, 0xea, 0xf7, 0xaa, 0xdf, 0x92, 0xbf, 0xe4, 0x26,
    0x43, 0xf4, 0x84, 0xa3, 0x0d, 0x5b, 0x5f, 0x2d, 0xbd, 0xc5, 0x7f, 0xea, 0xbf, 0x09, 0xc3, 0xb6, 0xd7, 0x0a, 0xb7,
    0x05, 0x5c, 0x21, 0xf2, 0x0c, 0x82, 0x6e, 0xd5, 0x66, 0xd9, 0x0b, 0x20, 0xf2, 0x00, 0x4a, 0xca, 0x16, 0xf1, 0x9d,
    0xdf, 0x78, 0x36, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};

// The same 168 bytes as make_corpus.py's quad_binary().
std::vector<unsigned char> quadBinary() {
  std::vector<float> f = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0,  // positions
                          0,  0,  1, 0, 0,  1, 0, 0, 1, 0,  0, 1,  // normals
                          0,  0,  1, 0, 1,  1, 0, 1};              // uvs
  std::vector<unsigned char> b(f.size() * 4);
  std::memcpy(b.data(), f.data(), b.size());
  const uint16_t idx[] = {0, 1, 2, 0, 2, 3, 2, 3};  // 6 indices, then 2 sparse indices
  b.insert(b.end(), reinterpret_cast<const unsigned char*>(idx), reinterpret_cast<const unsigned char*>(idx) + 16);
  const float sparse[] = {1, 1, 0.25f, -1, 1, 0.25f};
  b.insert(b.end(), reinterpret_cast<const unsigned char*>(sparse),
           reinterpret_cast<const unsigned char*>(sparse) + 24);
  return b;
}

std::string folder() {
  static std::string dir = [] {
    std::string d = fuzz::privateDir() + "/model";
    std::filesystem::create_directories(d);
    std::vector<unsigned char> bin = quadBinary();
    fuzz::writeFile(d + "/b.bin", bin.data(), bin.size());
    fuzz::writeFile(d + "/t.png", kPng, sizeof kPng);
    fuzz::writeFile(fuzz::privateDir() + "/b.bin", bin.data(), bin.size());  // the outside copy
    return d;
  }();
  return dir;
}

bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

void checkScene(const Scene& s, const GltfLimits& limits) {
  size_t triangles = 0;
  for (const Primitive& p : s.primitives) {
    if (p.indices.empty() || p.indices.size() % 3)
      fuzz::broken("primitive", "index count " + std::to_string(p.indices.size()));
    for (uint32_t i : p.indices)
      if (i >= p.vertices.size())
        fuzz::broken("primitive", "index " + std::to_string(i) + " >= " + std::to_string(p.vertices.size()));
    for (const Vertex& v : p.vertices) {
      if (!finite(v.position) || !finite(v.normal) || !std::isfinite(v.uv.x) || !std::isfinite(v.uv.y))
        fuzz::broken("vertex", "not finite");
      float len = glm::length(v.normal);
      if (!(std::abs(len - 1.0f) < 1e-3f)) fuzz::broken("vertex", "normal length " + std::to_string(len));
    }
    if (p.material < -1 || p.material >= int(s.materials.size()))
      fuzz::broken("primitive", "material " + std::to_string(p.material));
    if (!p.uv1.empty() && p.uv1.size() != p.vertices.size()) fuzz::broken("primitive", "TEXCOORD_1 count");
    for (const glm::vec2& uv : p.uv1)
      if (!std::isfinite(uv.x) || !std::isfinite(uv.y)) fuzz::broken("primitive", "TEXCOORD_1 not finite");
    triangles += p.indices.size() / 3;
  }
  if (triangles > size_t(limits.maxTriangles)) fuzz::broken("scene", std::to_string(triangles) + " triangles");
  auto textureOk = [&](int t, int channels) {
    return t == -1 || (t >= 0 && t < int(s.textures.size()) && s.textures[size_t(t)].channels == channels);
  };
  auto finiteUv = [](const UvTransform& t) { return finite(t.row0) && finite(t.row1); };
  for (const Material& m : s.materials) {
    if (!(m.roughnessFactor >= 0.0f && m.roughnessFactor <= 1.0f))
      fuzz::broken("material", "roughness " + std::to_string(m.roughnessFactor));
    if (!(m.roughnessOffset >= 0.0f && m.roughnessOffset + m.roughnessFactor <= 1.0f + 1e-6f))
      fuzz::broken("material", "roughness offset " + std::to_string(m.roughnessOffset));
    for (int set : {m.roughnessSet, m.normalSet, m.baseColorSet})
      if (set != 0 && set != 1) fuzz::broken("material", "UV set " + std::to_string(set));
    if (!textureOk(m.roughnessTexture, 1) || !textureOk(m.normalTexture, 4) || !textureOk(m.baseColorTexture, 4))
      fuzz::broken("material", "texture index");
    if (!std::isfinite(m.normalScale) || !finiteUv(m.roughnessUv) || !finiteUv(m.normalUv) || !finiteUv(m.baseColorUv))
      fuzz::broken("material", "non-finite normal scale or texture transform");
    for (int k = 0; k < 4; ++k)
      if (!(m.baseColorFactor[k] >= 0.0f && m.baseColorFactor[k] <= 1.0f)) fuzz::broken("material", "base colour");
  }
  for (const Primitive& p : s.primitives) {
    if (p.tangents.empty()) continue;
    if (p.tangents.size() != p.vertices.size()) fuzz::broken("primitive", "tangent count");
    for (size_t i = 0; i < p.tangents.size(); ++i) {
      const glm::vec4 t = p.tangents[i];
      if (!finite(glm::vec3(t)) || !(std::abs(glm::length(glm::vec3(t)) - 1.0f) < 1e-3f) ||
          (t.w != 1.0f && t.w != -1.0f))
        fuzz::broken("primitive", "tangent not unit or sign not +-1");
      if (!(std::abs(glm::dot(glm::vec3(t), p.vertices[i].normal)) < 1e-3f))
        fuzz::broken("primitive", "tangent not perpendicular");
    }
  }
  for (const Texture& t : s.textures) {
    if (t.width < 1 || t.height < 1 || t.width > limits.maxImageDimension || t.height > limits.maxImageDimension ||
        (t.channels != 1 && t.channels != 4) ||
        t.texels.size() != size_t(t.width) * size_t(t.height) * size_t(t.channels))
      fuzz::broken("texture", std::to_string(t.width) + "x" + std::to_string(t.height));
  }
  float extent = 0.0f;  // the radius is finite whenever the vertices span less than FLT_MAX
  for (const Primitive& p : s.primitives)
    for (const Vertex& v : p.vertices)
      extent = std::max({extent, std::abs(v.position.x), std::abs(v.position.y), std::abs(v.position.z)});
  if (!(s.radius >= 0.0f) || (extent < 1.7e38f && !std::isfinite(s.radius)))
    fuzz::broken("scene", "radius " + std::to_string(s.radius) + " for vertices within " + std::to_string(extent));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string dir = folder();
  const std::string path = dir + ((data[0] & 1) ? "/model.glb" : "/model.gltf");
  fuzz::writeFile(path, data + 1, size - 1);
  GltfLimits limits;
  limits.maxFileBytes = 1 << 20;
  limits.maxBufferBytes = 1 << 20;
  limits.maxTriangles = 1 << 15;
  limits.maxImageDimension = 64;
  limits.maxImagePixels = 1 << 12;
  limits.maxNodeDepth = 32;
  std::vector<std::string> opened;
  // Everything the loader can read: normal maps (tangents, generated or not) and base colour too.
  Result<Scene> r = loadGltf(path, limits, &opened, SceneContent{true, true});
  for (const std::string& p : opened)
    if (p.rfind(dir + "/", 0) != 0) fuzz::broken("confinement", "opened " + p);
  if (r) checkScene(*r, limits);
  else fuzz::checkError(r.error(), path);
  std::remove(path.c_str());
  return 0;
}
