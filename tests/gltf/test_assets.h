// test_assets.h — glTF test assets made with the libraries themselves: a UV sphere, plain, Draco and meshopt.
// Shared by renderer/io/gltf_loader_test.cpp and tests/gltf/make_test_gltf.cpp (the committed tests/data files).
#pragma once
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

namespace diffenv::testassets {

using Bytes = std::vector<unsigned char>;
using json = nlohmann::json;

template <class T>
void append(Bytes& b, const std::vector<T>& values) {
  const auto* p = reinterpret_cast<const unsigned char*>(values.data());
  b.insert(b.end(), p, p + values.size() * sizeof(T));
}

inline void pad4(Bytes& b) {
  while (b.size() % 4) b.push_back(0);
}

// A binary glTF from a JSON document and a BIN chunk (both padded to 4 bytes).
inline Bytes makeGlb(const std::string& text, Bytes bin) {
  std::string j = text;
  while (j.size() % 4) j += ' ';
  pad4(bin);
  auto u32 = [](Bytes& b, uint32_t v) { append(b, std::vector<uint32_t>{v}); };
  Bytes out = {'g', 'l', 'T', 'F'};
  u32(out, 2);
  u32(out, uint32_t(12 + 8 + j.size() + (bin.empty() ? 0 : 8 + bin.size())));
  u32(out, uint32_t(j.size()));
  u32(out, 0x4E4F534A);
  out.insert(out.end(), j.begin(), j.end());
  if (!bin.empty()) {
    u32(out, uint32_t(bin.size()));
    u32(out, 0x004E4942);
    out.insert(out.end(), bin.begin(), bin.end());
  }
  return out;
}

inline std::string base64(const Bytes& in) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    unsigned v = in[i] << 16 | (i + 1 < in.size() ? in[i + 1] << 8 : 0) | (i + 2 < in.size() ? in[i + 2] : 0);
    out += digits[v >> 18 & 63];
    out += digits[v >> 12 & 63];
    out += i + 1 < in.size() ? digits[v >> 6 & 63] : '=';
    out += i + 2 < in.size() ? digits[v & 63] : '=';
  }
  return out;
}

inline Bytes readBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

// A w x h PNG of `channels` 8-bit channels (written through OIIO to `scratch`, a file path, and read back).
inline Bytes pngBytes(const std::string& scratch, int w, int h, int channels, const std::vector<uint8_t>& texels) {
  auto out = OIIO::ImageOutput::create(scratch);
  OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
  if (!out || !out->open(scratch, spec) || !out->write_image(OIIO::TypeDesc::UINT8, texels.data()) || !out->close())
    return {};
  Bytes b = readBytes(scratch);
  std::filesystem::remove(scratch);
  return b;
}

// A UV sphere of radius 1 with both UV sets: TEXCOORD_0 (u around +Y, v from the top) and TEXCOORD_1 =
// (3u, 2v), so that every vertex tells which set a texture read (uv1 = (3, 2) * uv0, in any vertex order).
struct Mesh {
  std::vector<float> positions, normals, uv0, uv1;  // 3, 3, 2, 2 per vertex
  std::vector<uint32_t> indices;
  size_t vertices() const { return positions.size() / 3; }
};

inline Mesh sphere(int segments, int rings) {
  Mesh m;
  const double pi = 3.14159265358979323846;
  for (int j = 0; j <= rings; ++j) {
    const double v = double(j) / rings, polar = v * pi;
    const double sp = (j == 0 || j == rings) ? 0.0 : std::sin(polar);
    for (int i = 0; i <= segments; ++i) {
      const double u = double(i) / segments, phi = (u - 0.5) * 2.0 * pi;
      const float p[3] = {float(sp * std::sin(phi)), float(std::cos(polar)), float(-sp * std::cos(phi))};
      m.positions.insert(m.positions.end(), p, p + 3);
      m.normals.insert(m.normals.end(), p, p + 3);
      m.uv0.insert(m.uv0.end(), {float(u), float(v)});
      m.uv1.insert(m.uv1.end(), {float(3 * u), float(2 * v)});
    }
  }
  const uint32_t stride = uint32_t(segments + 1);
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      const uint32_t a = j * stride + i, b = a + 1, c = a + stride, d = c + 1;
      if (j != 0) m.indices.insert(m.indices.end(), {a, b, c});
      if (j != rings - 1) m.indices.insert(m.indices.end(), {b, d, c});
    }
  return m;
}

// A glTF document and its BIN chunk (buffer 0).
struct Gltf {
  json doc;
  Bytes bin;
  Bytes glb() const { return makeGlb(doc.dump(), bin); }
};

// One node, one mesh of one primitive (attributes and indices given), one material.
inline json oneMesh(const json& primitive, const json& material) {
  json j = {{"asset", {{"version", "2.0"}}},
            {"scene", 0},
            {"scenes", {{{"nodes", {0}}}}},
            {"nodes", {{{"mesh", 0}}}},
            {"materials", {material}}};
  j["meshes"] = {{{"primitives", {primitive}}}};
  return j;
}

inline json floatAccessor(int view, size_t count, const char* type) {
  json a = {{"componentType", 5126}, {"count", count}, {"type", type}};
  if (view >= 0) a["bufferView"] = view;
  return a;
}

// The sphere stored plainly (positions, normals, uv0, uv1 if `uv1`, uint16 indices) in buffer 0.
inline Gltf plainGltf(const Mesh& m, bool uv1, const json& material) {
  Gltf g;
  json views = json::array(), accessors = json::array(), attributes = json::object();
  auto add = [&](const std::vector<float>& values, const char* semantic, const char* type) {
    views.push_back({{"buffer", 0}, {"byteOffset", g.bin.size()}, {"byteLength", values.size() * 4}});
    append(g.bin, values);
    attributes[semantic] = accessors.size();
    accessors.push_back(floatAccessor(int(views.size()) - 1, m.vertices(), type));
  };
  add(m.positions, "POSITION", "VEC3");
  add(m.normals, "NORMAL", "VEC3");
  add(m.uv0, "TEXCOORD_0", "VEC2");
  if (uv1) add(m.uv1, "TEXCOORD_1", "VEC2");
  std::vector<uint16_t> idx(m.indices.begin(), m.indices.end());
  views.push_back({{"buffer", 0}, {"byteOffset", g.bin.size()}, {"byteLength", idx.size() * 2}});
  append(g.bin, idx);
  pad4(g.bin);
  accessors.push_back(
      {{"bufferView", views.size() - 1}, {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}});
  g.doc = oneMesh({{"attributes", attributes}, {"indices", accessors.size() - 1}, {"material", 0}}, material);
  g.doc["bufferViews"] = views;
  g.doc["accessors"] = accessors;
  g.doc["buffers"] = {{{"byteLength", g.bin.size()}}};
  return g;
}

// ---------------------------------------------------------------- KHR_draco_mesh_compression

inline int dracoAttribute(draco::Mesh& mesh, draco::GeometryAttribute::Type type, const std::vector<float>& values,
                          int components) {
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, int8_t(components), draco::DT_FLOAT32, false, sizeof(float) * components, 0);
  const int id = mesh.AddAttribute(ga, true, uint32_t(values.size() / components));
  for (size_t i = 0; i < values.size() / components; ++i)
    mesh.attribute(id)->SetAttributeValue(draco::AttributeValueIndex(uint32_t(i)), &values[i * components]);
  return id;
}

// The sphere as one Draco stream (edgebreaker, positions 14 bits, normals 10, UVs 12) in buffer 0; its
// accessors have no bufferView and the counts Draco encoded (it may merge points).
inline Gltf dracoGltf(const Mesh& m, bool uv1, const json& material) {
  draco::Mesh mesh;
  mesh.set_num_points(uint32_t(m.vertices()));
  json ids = {{"POSITION", dracoAttribute(mesh, draco::GeometryAttribute::POSITION, m.positions, 3)},
              {"NORMAL", dracoAttribute(mesh, draco::GeometryAttribute::NORMAL, m.normals, 3)},
              {"TEXCOORD_0", dracoAttribute(mesh, draco::GeometryAttribute::TEX_COORD, m.uv0, 2)}};
  if (uv1) ids["TEXCOORD_1"] = dracoAttribute(mesh, draco::GeometryAttribute::TEX_COORD, m.uv1, 2);
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3)
    mesh.AddFace(
        {draco::PointIndex(m.indices[t]), draco::PointIndex(m.indices[t + 1]), draco::PointIndex(m.indices[t + 2])});
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 10);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 12);
  encoder.SetSpeedOptions(5, 5);
  draco::EncoderBuffer buffer;
  if (!encoder.EncodeMeshToBuffer(mesh, &buffer).ok()) return {};
  // The counts as a decoder sees them (the encoder may merge points).
  draco::DecoderBuffer in;
  in.Init(buffer.data(), buffer.size());
  auto decoded = draco::Decoder().DecodeMeshFromBuffer(&in);
  if (!decoded.ok()) return {};
  const size_t points = decoded.value()->num_points(), faces = decoded.value()->num_faces();
  Gltf g;
  g.bin.assign(buffer.data(), buffer.data() + buffer.size());
  json accessors = {floatAccessor(-1, points, "VEC3"), floatAccessor(-1, points, "VEC3"),
                    floatAccessor(-1, points, "VEC2")};
  json attributes = {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}};
  if (uv1) {
    accessors.push_back(floatAccessor(-1, points, "VEC2"));
    attributes["TEXCOORD_1"] = 3;
  }
  accessors.push_back({{"componentType", 5125}, {"count", 3 * faces}, {"type", "SCALAR"}});
  json primitive = {{"attributes", attributes}, {"indices", accessors.size() - 1}, {"material", 0}};
  primitive["extensions"]["KHR_draco_mesh_compression"] = {{"bufferView", 0}, {"attributes", ids}};
  g.doc = oneMesh(primitive, material);
  g.doc["accessors"] = accessors;
  g.doc["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", g.bin.size()}}};
  pad4(g.bin);
  g.doc["buffers"] = {{{"byteLength", g.bin.size()}}};
  g.doc["extensionsUsed"] = g.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  return g;
}

// ---------------------------------------------------------------- EXT_meshopt_compression

// Appends one compressed bufferView: `raw` (count x stride bytes, already filtered) encoded in `mode`
// into buffer 0 (the BIN chunk), its uncompressed place at `fallbackOffset` in buffer 1 (the fallback).
inline json meshoptView(Gltf& g, const Bytes& raw, size_t count, size_t stride, const char* mode, const char* filter,
                        size_t* fallbackOffset) {
  Bytes encoded;
  if (std::strcmp(mode, "ATTRIBUTES") == 0) {
    encoded.resize(meshopt_encodeVertexBufferBound(count, stride));
    encoded.resize(meshopt_encodeVertexBuffer(encoded.data(), encoded.size(), raw.data(), count, stride));
  } else {
    std::vector<uint32_t> idx(count);
    for (size_t i = 0; i < count; ++i) {
      uint32_t v = 0;
      std::memcpy(&v, raw.data() + i * stride, stride);
      idx[i] = v;
    }
    const bool triangles = std::strcmp(mode, "TRIANGLES") == 0;
    encoded.resize(triangles ? meshopt_encodeIndexBufferBound(count, count)
                             : meshopt_encodeIndexSequenceBound(count, count));
    encoded.resize(triangles ? meshopt_encodeIndexBuffer(encoded.data(), encoded.size(), idx.data(), count)
                             : meshopt_encodeIndexSequence(encoded.data(), encoded.size(), idx.data(), count));
  }
  json ext = {{"buffer", 0},
              {"byteOffset", g.bin.size()},
              {"byteLength", encoded.size()},
              {"byteStride", stride},
              {"count", count},
              {"mode", mode}};
  if (filter) ext["filter"] = filter;
  g.bin.insert(g.bin.end(), encoded.begin(), encoded.end());
  pad4(g.bin);
  json view = {{"buffer", 1}, {"byteOffset", *fallbackOffset}, {"byteLength", count * stride}};
  if (std::strcmp(mode, "ATTRIBUTES") == 0) view["byteStride"] = stride;
  view["extensions"]["EXT_meshopt_compression"] = ext;
  *fallbackOffset += (count * stride + 3) / 4 * 4;
  return view;
}

template <class T>
Bytes asBytes(const std::vector<T>& v) {
  Bytes b;
  append(b, v);
  return b;
}

// The sphere with every view compressed: positions EXPONENTIAL (float), normals OCTAHEDRAL (8-bit), UVs
// plain floats, the first half of the triangles in TRIANGLES mode and the second half (a second
// primitive) in INDICES mode, and an (unused) rotation accessor QUATERNION-filtered; buffer 1 is a
// fallback buffer without data. Needs KHR_mesh_quantization for the 8-bit normals.
inline Gltf meshoptGltf(const Mesh& m, bool uv1, const json& material) {
  Gltf g;
  size_t fallback = 0;
  const size_t n = m.vertices();
  json views = json::array(), accessors = json::array(), attributes = json::object();
  auto accessor = [&](json view, json a) {
    views.push_back(std::move(view));
    a["bufferView"] = views.size() - 1;
    accessors.push_back(std::move(a));
    return accessors.size() - 1;
  };
  Bytes pos(n * 12);
  meshopt_encodeFilterExp(pos.data(), n, 12, 15, m.positions.data());
  attributes["POSITION"] = accessor(meshoptView(g, pos, n, 12, "ATTRIBUTES", "EXPONENTIAL", &fallback),
                                    {{"componentType", 5126}, {"count", n}, {"type", "VEC3"}});
  std::vector<float> n4;
  for (size_t i = 0; i < n; ++i)
    n4.insert(n4.end(), {m.normals[3 * i], m.normals[3 * i + 1], m.normals[3 * i + 2], 0.0f});
  Bytes nrm(n * 4);
  meshopt_encodeFilterOct(nrm.data(), n, 4, 8, n4.data());
  attributes["NORMAL"] = accessor(meshoptView(g, nrm, n, 4, "ATTRIBUTES", "OCTAHEDRAL", &fallback),
                                  {{"componentType", 5120}, {"normalized", true}, {"count", n}, {"type", "VEC3"}});
  attributes["TEXCOORD_0"] = accessor(meshoptView(g, asBytes(m.uv0), n, 8, "ATTRIBUTES", nullptr, &fallback),
                                      {{"componentType", 5126}, {"count", n}, {"type", "VEC2"}});
  if (uv1)
    attributes["TEXCOORD_1"] = accessor(meshoptView(g, asBytes(m.uv1), n, 8, "ATTRIBUTES", "NONE", &fallback),
                                        {{"componentType", 5126}, {"count", n}, {"type", "VEC2"}});
  const size_t half = m.indices.size() / 6 * 3;
  std::vector<uint16_t> first(m.indices.begin(), m.indices.begin() + long(half)),
      second(m.indices.begin() + long(half), m.indices.end());
  json a = {{"componentType", 5123}, {"type", "SCALAR"}};
  a["count"] = first.size();
  const size_t i0 = accessor(meshoptView(g, asBytes(first), first.size(), 2, "TRIANGLES", nullptr, &fallback), a);
  a["count"] = second.size();
  const size_t i1 = accessor(meshoptView(g, asBytes(second), second.size(), 2, "INDICES", nullptr, &fallback), a);
  const std::vector<float> quats = {0, 0, 0, 1, 0, 0.70710678f, 0, 0.70710678f};
  Bytes q(2 * 8);
  meshopt_encodeFilterQuat(q.data(), 2, 8, 12, quats.data());
  accessor(meshoptView(g, q, 2, 8, "ATTRIBUTES", "QUATERNION", &fallback),
           {{"componentType", 5122}, {"normalized", true}, {"count", 2}, {"type", "VEC4"}});
  g.doc = oneMesh({{"attributes", attributes}, {"indices", i0}, {"material", 0}}, material);
  g.doc["meshes"][0]["primitives"].push_back({{"attributes", attributes}, {"indices", i1}, {"material", 0}});
  g.doc["bufferViews"] = views;
  g.doc["accessors"] = accessors;
  g.doc["buffers"] = {{{"byteLength", g.bin.size()}},
                      {{"byteLength", fallback}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}};
  g.doc["extensionsUsed"] = {"EXT_meshopt_compression", "KHR_mesh_quantization"};
  g.doc["extensionsRequired"] = {"EXT_meshopt_compression", "KHR_mesh_quantization"};
  return g;
}

}  // namespace diffenv::testassets
