// gltf_loader.cpp — loads .gltf/.glb into the scene model: sandboxed tinygltf parse, node walk, repaired triangles.
#include "renderer/io/gltf_loader.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <new>
#include <tuple>

#include <tiny_gltf.h>
#include <glm/gtc/constants.hpp>
#include <glm/gtc/matrix_inverse.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "renderer/core/strings.h"
#include "renderer/io/gltf_compression.h"
#include "renderer/io/gltf_validate.h"
#include "renderer/io/texture_decode.h"

namespace diffenv {
namespace {

namespace fs = std::filesystem;
using gltf::quoteText;
using u64 = unsigned long long;

constexpr long long kMaxNodeInstances = 1ll << 20;  // a node DAG can reach 2^depth instances
constexpr size_t kMaxCameras = 1024;                // cameras kept (the --camera-index range)

std::string str(u64 v) { return std::to_string(v); }

// Limits as unsigned counts, saturated so that 3 x triangles cannot wrap.
u64 triangleCap(const GltfLimits& limits) { return std::clamp<long long>(limits.maxTriangles, 0, 1ll << 40); }
u64 vertexCap(const GltfLimits& limits) {
  return std::min<u64>(std::max<u64>(3 * triangleCap(limits), 1u << 16), 0xFFFFFFFFu);  // indices are uint32
}

std::string oneLine(std::string s) {
  for (char& c : s)
    if ((unsigned char)c < 0x20) c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.size() > 240 ? s.substr(0, 240) + "..." : s;
}

// ---------------------------------------------------------------- parsing (sandboxed tinygltf)

struct Parsed {
  tinygltf::Model model;
  gltf::Sandbox sandbox;
  std::vector<int> fallbackBuffers;  // EXT_meshopt_compression fallback buffers, replaced before tinygltf read them
};

std::string lastLine(const std::string& text) {
  std::string line, last;
  for (char c : text + "\n") {
    if (c != '\n') {
      line += c;
    } else {
      if (!oneLine(line).empty()) last = line;
      line.clear();
    }
  }
  return oneLine(last);
}

std::string parseModel(const std::string& path, bool binary, const GltfLimits& limits, const SceneContent& content,
                       std::vector<std::string>* opened, Parsed* out) {
  std::error_code ec;
  fs::path canon = fs::canonical(path, ec);
  if (ec) return ec == std::errc::no_such_file_or_directory ? "file not found" : "cannot open: " + ec.message();
  std::vector<unsigned char> bytes;
  std::string problem =
      gltf::readRegularFile(canon.string(), std::min(limits.maxFileBytes, 0xFFFFFFFFll), &bytes, opened);
  if (!problem.empty()) return problem;

  std::string_view json(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  if (binary && !(problem = gltf::checkGlbContainer(bytes, &json)).empty()) return problem;
  gltf::JsonFacts facts;
  if (!(problem = gltf::prescanJson(json, binary, limits, &facts)).empty()) return problem;
  out->fallbackBuffers = facts.fallbackBuffers;
  if (!facts.rewrittenJson.empty()) {  // EXT_meshopt_compression fallback buffers replaced
    if (binary) bytes = gltf::replaceGlbJson(bytes, facts.rewrittenJson);
    else bytes.assign(facts.rewrittenJson.begin(), facts.rewrittenJson.end());
    if (bytes.size() > 0xFFFFFFFFu) return "is too large once its fallback buffers are replaced";
    if (!binary) json = std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }

  gltf::Sandbox& box = out->sandbox;
  box.folder = canon.parent_path().string();
  box.maxFileBytes = limits.maxFileBytes;
  box.opened = opened;
  // Images nothing shades with (or that `content` leaves out) are never opened; their keys are skipped
  // unless a needed file shares them.
  std::set<std::string> needed;
  for (const std::string& uri : facts.bufferUris)
    needed.insert(gltf::sandboxKey(box, gltf::urlDecodeLikeTinygltf(uri)));
  gltf::ImageCapture capture;
  const uint8_t roles = gltf::rolesLoaded(content);
  for (size_t i = 0; i < facts.imageUris.size(); ++i) {
    std::string key = gltf::sandboxKey(box, gltf::urlDecodeLikeTinygltf(facts.imageUris[i]));
    capture.wanted.push_back((facts.imageRoles[i] & roles) != 0);
    if (capture.wanted.back()) needed.insert(key);
    else if (!facts.imageUris[i].empty()) box.skipped.insert(key);
  }
  for (const std::string& key : needed) box.skipped.erase(key);

  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(gltf::sandboxCallbacks(&box));
  loader.SetImageLoader(&gltf::captureEncodedImage, &capture);
  std::string err, warn;
  bool ok =
      binary ? loader.LoadBinaryFromMemory(&out->model, &err, &warn, bytes.data(), unsigned(bytes.size()), box.folder)
             : loader.LoadASCIIFromString(&out->model, &err, &warn, json.data(), unsigned(json.size()), box.folder);
  if (ok) return "";
  std::string cause = lastLine(err);
  bool fileProblem =
      cause.find("File not found") != std::string::npos || cause.find("File read error") != std::string::npos;
  if (fileProblem && !box.lastProblem.empty()) return box.lastProblem;
  return cause.empty() ? "tinygltf could not parse the file" : cause;
}

// ---------------------------------------------------------------- repairs, reported as warnings

struct Repairs {
  u64 zeroArea = 0, nonFinite = 0, badNormals = 0, badUvs = 0, trailingIndices = 0;
  u64 generatedNormals = 0, nonTriangle = 0, noPosition = 0, dropped = 0, overflow = 0, degenerate = 0;
  u64 generatedTangents = 0, badTangents = 0, madeUpTangents = 0, splitVertices = 0, normalMapNoUv = 0;
  u64 noUv1 = 0;
  std::string firstDegenerate;
  std::vector<std::string> notes;  // one-off remarks (materials, textures)

  void report(const std::string& name, std::vector<std::string>& out, bool empty) const {
    auto add = [&](u64 n, const std::string& what) {
      if (n) out.push_back(name + ": " + str(n) + " " + what);
    };
    add(degenerate, "mesh instance(s) skipped: " + firstDegenerate);
    add(overflow, "mesh instance(s) skipped: vertices overflow float after the node transform");
    add(nonTriangle, "point/line primitive(s) skipped (only triangles are drawn)");
    add(noPosition, "primitive(s) without POSITION skipped");
    add(trailingIndices, "trailing index(es) that do not form a triangle ignored");
    add(nonFinite, "triangle(s) with non-finite positions skipped");
    add(zeroArea, "zero-area triangle(s) skipped");
    add(dropped, "primitive instance(s) left without triangles dropped");
    add(generatedNormals, "primitive instance(s) without NORMAL: smooth normals generated");
    add(badNormals, "zero-length or non-finite normal(s) replaced by generated ones");
    add(badUvs, "non-finite texture coordinate(s) set to 0");
    add(generatedTangents, "normal-mapped primitive instance(s) without TANGENT: tangents generated");
    add(badTangents, "zero-length, non-finite or normal-parallel TANGENT(s) replaced by generated ones");
    add(madeUpTangents, "vertex(es) whose triangles all have degenerate normal-map UVs: tangent frame made up");
    add(splitVertices, "vertex(es) split at mirrored normal-map UV seams (each side keeps its tangent)");
    add(normalMapNoUv, "normal-mapped primitive instance(s) without the map's UV set drawn without the normal map");
    add(noUv1, "primitive instance(s) without TEXCOORD_1, which their material's textures name: TEXCOORD_0 used");
    for (const std::string& note : notes) out.push_back(name + ": " + note);
    if (empty) out.push_back(name + ": the scene has no triangles (only the background is drawn)");
  }
};

// ---------------------------------------------------------------- mesh primitives in their own space

struct LocalPrim {
  bool skip = false;                // points, lines or no POSITION: nothing to draw
  std::vector<float> positions;     // 3 per vertex
  std::vector<float> normals;       // 3 per vertex, or empty: generate
  std::vector<float> uvs;           // 2 per vertex, or empty: no TEXCOORD_0
  std::vector<float> uvs1;          // 2 per vertex, or empty: no TEXCOORD_1, or not read (no texture names it)
  std::vector<float> tangents;      // 4 per vertex, or empty: none in the file, or not needed (no normal map)
  std::vector<uint32_t> triangles;  // 3 per triangle, in the file's winding
};

bool findAttribute(const tinygltf::Primitive& p, const char* name, int* accessor) {
  auto it = p.attributes.find(name);
  if (it == p.attributes.end()) return false;
  *accessor = it->second;
  return true;
}

std::string formatOf(const tinygltf::Accessor& a) {
  return "componentType " + std::to_string(a.componentType) + ", " + std::to_string(gltf::componentsOf(a.type)) +
         " component(s)" + (a.normalized ? ", normalized" : "");
}

// The formats glTF 2.0 allows per attribute; `quantized` (KHR_mesh_quantization) adds 8- and 16-bit integers.
bool formatAllowed(const tinygltf::Accessor& a, const std::string& semantic, bool quantized) {
  const int c = a.componentType;
  const bool f32 = c == TINYGLTF_COMPONENT_TYPE_FLOAT;
  const bool i8 = c == TINYGLTF_COMPONENT_TYPE_BYTE, u8 = c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  const bool i16 = c == TINYGLTF_COMPONENT_TYPE_SHORT, u16 = c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  if (semantic == "indices")
    return a.type == TINYGLTF_TYPE_SCALAR && (u8 || u16 || c == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  if (semantic == "TEXCOORD_0" || semantic == "TEXCOORD_1")
    return a.type == TINYGLTF_TYPE_VEC2 &&
           (f32 || (a.normalized && (u8 || u16)) || (quantized && (i8 || u8 || i16 || u16)));
  if (semantic == "POSITION") return a.type == TINYGLTF_TYPE_VEC3 && (f32 || (quantized && (i8 || u8 || i16 || u16)));
  const int type = semantic == "TANGENT" ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3;  // NORMAL
  return a.type == type && (f32 || (quantized && a.normalized && (i8 || i16)));
}

std::string checkAccessor(const tinygltf::Model& m, int index, const std::string& semantic, u64 maxCount,
                          bool quantized) {
  if (index < 0 || size_t(index) >= m.accessors.size())
    return semantic + " refers to accessor " + std::to_string(index) + " (there are " + str(m.accessors.size()) + ")";
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  if (!formatAllowed(a, semantic, quantized)) {
    const bool wouldBe = !quantized && formatAllowed(a, semantic, true);
    return semantic + " accessor " + std::to_string(index) + " has an unsupported format (" + formatOf(a) +
           (wouldBe ? "; quantized attributes need KHR_mesh_quantization in extensionsUsed)" : ")");
  }
  if (a.count > maxCount)
    return semantic + " accessor " + std::to_string(index) + " has " + str(a.count) + " elements (limit " +
           str(maxCount) + ")";
  return "";
}

// Triangles a primitive yields, from the accessor counts alone (for the budget, before anything is read).
std::string triangleCount(const tinygltf::Model& m, const tinygltf::Primitive& p, u64* out) {
  *out = 0;
  if (p.mode < TINYGLTF_MODE_TRIANGLES || p.mode > TINYGLTF_MODE_TRIANGLE_FAN) return "";
  int index = gltf::dracoIndices(p);  // p.indices, or a Draco primitive's (moved by prescanJson)
  if (index == -1 && !findAttribute(p, "POSITION", &index)) return "";
  if (index < 0 || size_t(index) >= m.accessors.size())
    return "refers to accessor " + std::to_string(index) + " (there are " + str(m.accessors.size()) + ")";
  u64 n = m.accessors[size_t(index)].count;
  *out = p.mode == TINYGLTF_MODE_TRIANGLES ? n / 3 : n >= 3 ? n - 2 : 0;
  return "";
}

void toTriangleList(int mode, std::vector<uint32_t>&& idx, Repairs& rep, std::vector<uint32_t>* out) {
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    rep.trailingIndices += idx.size() % 3;
    idx.resize(idx.size() / 3 * 3);
    *out = std::move(idx);
    return;
  }
  size_t n = idx.size() >= 3 ? idx.size() - 2 : 0;
  out->resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    uint32_t* t = out->data() + 3 * i;
    if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      t[0] = idx[i + 1], t[1] = idx[i + 2], t[2] = idx[0];
    } else {  // strip: every other triangle swaps its last two vertices to keep the winding
      t[0] = idx[i], t[1] = idx[i + 1 + i % 2], t[2] = idx[i + 2 - i % 2];
    }
  }
}

// What a primitive's attributes are read for.
struct ReadOptions {
  bool tangents = false;   // its material is normal-mapped: TANGENT too, if present
  bool uv1 = false;        // a texture of its material reads TEXCOORD_1: that too, if present
  bool quantized = false;  // KHR_mesh_quantization is used
};

// The vertex attributes a primitive is read for, where LocalPrim keeps them.
struct AttributeSlot {
  const char* semantic;
  std::vector<float> LocalPrim::*values;
};
constexpr AttributeSlot kAttributes[] = {{"POSITION", &LocalPrim::positions},
                                         {"NORMAL", &LocalPrim::normals},
                                         {"TEXCOORD_0", &LocalPrim::uvs},
                                         {"TEXCOORD_1", &LocalPrim::uvs1},
                                         {"TANGENT", &LocalPrim::tangents}};

bool wanted(const AttributeSlot& a, const ReadOptions& ro) {
  return (a.values != &LocalPrim::tangents || ro.tangents) && (a.values != &LocalPrim::uvs1 || ro.uv1);
}

// Checks and reads the attributes (from the accessors, or from `draco` where it holds them); *n: the vertex count.
std::string readAttributes(const tinygltf::Model& m, const tinygltf::Primitive& p, const ReadOptions& ro,
                           u64 maxVertices, const gltf::DracoPrimitive* draco, LocalPrim* out, u64* n) {
  for (const AttributeSlot& a : kAttributes) {
    int index = -1;
    if (!wanted(a, ro) || !findAttribute(p, a.semantic, &index)) continue;
    std::string problem = checkAccessor(m, index, a.semantic, maxVertices, ro.quantized);
    if (!problem.empty()) return problem;
    const u64 count = m.accessors[size_t(index)].count;
    if (a.values == &LocalPrim::positions) *n = count;
    else if (count != *n)
      return std::string(a.semantic) + " has " + str(count) + " elements but POSITION has " + str(*n);
    auto decoded = draco ? draco->attributes.find(a.semantic) : gltf::DracoPrimitive::Attributes::const_iterator{};
    if (draco && decoded != draco->attributes.end()) out->*a.values = decoded->second;
    else if (!(problem = gltf::readFloats(m, index, &(out->*a.values))).empty()) return problem;
  }
  return "";
}

std::string readTriangles(const tinygltf::Model& m, const tinygltf::Primitive& p, const GltfLimits& limits,
                          const ReadOptions& ro, const gltf::DracoPrimitive* draco, u64 n, Repairs& rep,
                          LocalPrim* out) {
  std::vector<uint32_t> idx;
  std::string problem;
  const int indices = draco ? draco->indicesAccessor : p.indices;
  if (indices >= 0) {
    if (!(problem = checkAccessor(m, indices, "indices", 3 * triangleCap(limits) + 2, ro.quantized)).empty())
      return problem;
    if (draco) idx = draco->indices;  // its count was checked against the accessor's
    else if (!(problem = gltf::readIndices(m, indices, &idx)).empty()) return problem;
    for (size_t i = 0; i < idx.size(); ++i)
      if (idx[i] >= n)
        return "index " + str(idx[i]) + " at position " + str(i) + " is not below the vertex count " + str(n);
  } else if (indices < -1) {
    return "indices refers to accessor " + std::to_string(indices);
  } else if (draco) {
    idx = draco->indices;  // each below the point count, which is POSITION's
  } else {
    idx.resize(size_t(n));
    for (size_t i = 0; i < idx.size(); ++i) idx[i] = uint32_t(i);
  }
  toTriangleList(p.mode, std::move(idx), rep, &out->triangles);
  return "";
}

std::string decodeLocal(const tinygltf::Model& m, const tinygltf::Primitive& p, const GltfLimits& limits,
                        const ReadOptions& ro, Repairs& rep, LocalPrim* out) {
  if (p.mode >= TINYGLTF_MODE_POINTS && p.mode < TINYGLTF_MODE_TRIANGLES) {
    rep.nonTriangle++;
    out->skip = true;
    return "";
  }
  if (p.mode < 0 || p.mode > TINYGLTF_MODE_TRIANGLE_FAN) return "has mode " + std::to_string(p.mode) + " (not 0..6)";
  int pos = -1;
  if (!findAttribute(p, "POSITION", &pos)) {
    rep.noPosition++;
    out->skip = true;
    return "";
  }
  const u64 maxVertices = vertexCap(limits);
  std::unique_ptr<gltf::DracoPrimitive> draco;
  if (p.extensions.count(gltf::kDracoExtension)) {
    std::vector<std::string> semantics;
    for (const AttributeSlot& a : kAttributes)
      if (wanted(a, ro)) semantics.push_back(a.semantic);
    draco = std::make_unique<gltf::DracoPrimitive>();
    std::string problem = gltf::decodeDraco(m, p, semantics, maxVertices, draco.get());
    if (!problem.empty()) return problem;
  }
  u64 n = 0;
  std::string problem = readAttributes(m, p, ro, maxVertices, draco.get(), out, &n);
  if (problem.empty()) problem = readTriangles(m, p, limits, ro, draco.get(), n, rep, out);
  return problem;
}

class Geometry {
 public:
  Geometry(const tinygltf::Model& m, const GltfLimits& limits, Repairs& rep)
      : m_(m), limits_(limits), rep_(rep), cache_(m.meshes.size()) {}

  // Primitive `prim` of mesh `mesh`, read and checked once however many nodes instance it (`ro` depends
  // only on the primitive, so every instance asks the same).
  std::string get(int mesh, size_t prim, const ReadOptions& ro, const LocalPrim** out) {
    auto& row = cache_[size_t(mesh)];
    if (row.empty()) row.resize(m_.meshes[size_t(mesh)].primitives.size());
    if (!row[prim]) {
      auto local = std::make_unique<LocalPrim>();
      std::string problem = decodeLocal(m_, m_.meshes[size_t(mesh)].primitives[prim], limits_, ro, rep_, local.get());
      if (!problem.empty()) return problem;
      row[prim] = std::move(local);
    }
    *out = row[prim].get();
    return "";
  }

 private:
  const tinygltf::Model& m_;
  const GltfLimits& limits_;
  Repairs& rep_;
  std::vector<std::vector<std::unique_ptr<LocalPrim>>> cache_;
};

// ---------------------------------------------------------------- one instance in world space

// v / |v| computed without overflow or underflow, or 0 when v is zero or not finite.
glm::dvec3 unitOrZero(glm::dvec3 v) {
  double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  if (!(m > 0.0) || !std::isfinite(m)) return glm::dvec3(0.0);
  v /= m;
  return v / glm::length(v);
}

// Twice the area times the unit normal of a counter-clockwise triangle, in double precision.
glm::dvec3 faceNormal(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c) {
  return glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
}

bool fitsFloat(const glm::dvec3& v) {
  return std::abs(v.x) <= FLT_MAX && std::abs(v.y) <= FLT_MAX && std::abs(v.z) <= FLT_MAX;  // NaN fails too
}

// Why `world` cannot be applied to a mesh, or "".
std::string transformProblem(const glm::dmat4& world) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(world[c][r])) return "non-finite node transform";
  if (world[0][3] != 0.0 || world[1][3] != 0.0 || world[2][3] != 0.0 || world[3][3] != 1.0)
    return "projective (non-affine) node matrix";
  glm::dmat3 a(world);
  for (int c = 0; c < 3; ++c) {
    a[c] = unitOrZero(a[c]);
    if (a[c] == glm::dvec3(0.0)) return "degenerate node transform (zero scale)";
  }
  if (std::abs(glm::determinant(a)) < 1e-8) return "degenerate node transform (determinant near 0)";
  return "";
}

// The instance's positions in world space; bad[i] = 1 for a vertex no triangle uses or that is not finite.
// False when a transformed vertex overflows float (the mesh is then skipped).
bool worldPositions(const LocalPrim& lp, const glm::dmat3& lin, const glm::dvec3& shift, std::vector<glm::vec3>& wp,
                    std::vector<uint8_t>& bad) {
  const size_t n = lp.positions.size() / 3;
  wp.assign(n, glm::vec3(0.0f));
  bad.assign(n, 1);
  for (uint32_t v : lp.triangles) bad[v] = 0;
  for (size_t i = 0; i < n; ++i) {
    if (bad[i]) continue;
    glm::dvec3 p(lp.positions[3 * i], lp.positions[3 * i + 1], lp.positions[3 * i + 2]);
    if (!fitsFloat(p)) {
      bad[i] = 1;
      continue;
    }
    glm::dvec3 q = lin * p + shift;
    if (!fitsFloat(q)) return false;
    wp[i] = glm::vec3(q);
  }
  return true;
}

// The triangles kept (finite, non-zero area, counter-clockwise after a mirroring `flip`) as out->indices
// into a compact vertex list; returns, per output vertex, the local vertex it comes from.
std::vector<uint32_t> keptTriangles(const LocalPrim& lp, const std::vector<glm::vec3>& wp,
                                    const std::vector<uint8_t>& bad, bool flip, Repairs& rep, Primitive* out) {
  std::vector<uint32_t> remap(wp.size(), UINT32_MAX), source;
  out->indices.reserve(lp.triangles.size());
  for (size_t t = 0; t + 2 < lp.triangles.size(); t += 3) {
    uint32_t v[3] = {lp.triangles[t], lp.triangles[t + 1], lp.triangles[t + 2]};
    if (flip) std::swap(v[1], v[2]);
    if (bad[v[0]] || bad[v[1]] || bad[v[2]]) {
      rep.nonFinite++;
      continue;
    }
    if (unitOrZero(faceNormal(wp[v[0]], wp[v[1]], wp[v[2]])) == glm::dvec3(0.0)) {
      rep.zeroArea++;
      continue;
    }
    for (uint32_t k : v) {
      if (remap[k] == UINT32_MAX) {
        remap[k] = uint32_t(source.size());
        source.push_back(k);
      }
      out->indices.push_back(remap[k]);
    }
  }
  return source;
}

// Smooth area-weighted normals from the kept triangles for the vertices marked in `needs`; a vertex whose
// sum cancels takes a face normal.
void smoothNormals(Primitive* out, const std::vector<uint8_t>& needs) {
  const size_t count = out->vertices.size();
  const std::vector<uint32_t>& idx = out->indices;
  auto face = [&](size_t f) {
    return faceNormal(out->vertices[idx[f]].position, out->vertices[idx[f + 1]].position,
                      out->vertices[idx[f + 2]].position);
  };
  std::vector<glm::dvec3> sum(count, glm::dvec3(0.0));
  std::vector<uint32_t> firstFace(count, UINT32_MAX);
  for (size_t f = 0; f < idx.size(); f += 3) {
    glm::dvec3 weighted = face(f);  // crosses of float positions lie in 1e-90..1e78: double sums stay finite
    for (size_t k = f; k < f + 3; ++k) {
      sum[idx[k]] += weighted;
      if (firstFace[idx[k]] == UINT32_MAX) firstFace[idx[k]] = uint32_t(f);
    }
  }
  for (size_t i = 0; i < count; ++i) {
    if (!needs[i]) continue;
    glm::dvec3 nrm = unitOrZero(sum[i]);
    if (nrm == glm::dvec3(0.0)) nrm = unitOrZero(face(firstFace[i]));  // every kept face has a normal
    out->vertices[i].normal = glm::vec3(nrm);
  }
}

// Texture coordinate `s` of a UV set (2 floats per vertex); a non-finite one is 0 (counted).
glm::vec2 finiteUv(const std::vector<float>& uvs, size_t s, Repairs& rep) {
  const glm::vec2 uv(uvs[2 * s], uvs[2 * s + 1]);
  const bool finite = std::isfinite(uv.x) && std::isfinite(uv.y);
  rep.badUvs += finite ? 0 : 1;
  return finite ? uv : glm::vec2(0.0f);
}

// Builds one world-space instance; false when a vertex overflows float (the mesh is then skipped).
// `fileTangents`, when given and the file has TANGENT: per output vertex, the tangent carried to world space by
// the node's linear part (a direction on the surface, not a normal) and its sign, mirrored with the winding.
bool buildInstance(const LocalPrim& lp, const glm::dmat4& world, Repairs& rep, Primitive* out,
                   std::vector<glm::dvec4>* fileTangents) {
  const glm::dmat3 lin(world);
  // Unit columns for the orientation (a tiny scale's determinant underflows); normals only need a direction,
  // so the inverse transpose is taken of lin scaled to unit size.
  const glm::dmat3 unit(unitOrZero(lin[0]), unitOrZero(lin[1]), unitOrZero(lin[2]));
  const bool flip = glm::determinant(unit) < 0.0;  // mirrored: reverse the winding to stay counter-clockwise
  double size = 0.0;
  for (int c = 0; c < 3; ++c) size = std::max({size, std::abs(lin[c].x), std::abs(lin[c].y), std::abs(lin[c].z)});
  const glm::dmat3 normalMatrix = glm::inverseTranspose(lin / size);
  std::vector<glm::vec3> wp;
  std::vector<uint8_t> bad;
  if (!worldPositions(lp, lin, glm::dvec3(world[3]), wp, bad)) return false;
  const std::vector<uint32_t> source = keptTriangles(lp, wp, bad, flip, rep, out);

  const size_t count = source.size();
  out->vertices.resize(count);
  if (fileTangents && !lp.tangents.empty()) {
    fileTangents->resize(count);
    for (size_t i = 0; i < count; ++i) {
      const float* t = &lp.tangents[4 * size_t(source[i])];
      const glm::dvec3 tw = lin * glm::dvec3(t[0], t[1], t[2]);
      (*fileTangents)[i] = glm::dvec4(tw, std::isfinite(t[3]) ? (t[3] < 0.0f ? -1.0 : 1.0) * (flip ? -1.0 : 1.0) : NAN);
    }
  }
  out->hasUv = !lp.uvs.empty();
  if (!lp.uvs1.empty()) out->uv1.resize(count);
  bool generate = lp.normals.empty();
  if (generate) rep.generatedNormals++;
  std::vector<uint8_t> needs(count, generate ? 1 : 0);
  for (size_t i = 0; i < count; ++i) {
    Vertex& vert = out->vertices[i];
    size_t s = source[i];
    vert.position = wp[s];
    vert.uv = out->hasUv ? finiteUv(lp.uvs, s, rep) : glm::vec2(0.0f);
    if (!out->uv1.empty()) out->uv1[i] = finiteUv(lp.uvs1, s, rep);
    if (!generate) {
      glm::dvec3 nrm =
          unitOrZero(normalMatrix * glm::dvec3(lp.normals[3 * s], lp.normals[3 * s + 1], lp.normals[3 * s + 2]));
      vert.normal = glm::vec3(nrm);
      if (nrm == glm::dvec3(0.0)) needs[i] = 1, rep.badNormals++;
    }
  }
  if (std::find(needs.begin(), needs.end(), 1) != needs.end()) smoothNormals(out, needs);
  return true;
}

// ---------------------------------------------------------------- tangents for normal maps

// The unit direction of x in the plane of the unit normal n, or 0 when what is left of x there is below
// 1e-6 of `scale` (x along n, or a sum that cancels): that rest is rounding, whose direction means nothing
// and is not perpendicular to n (dp/du nearly along a vertex normal, a tangent sum of 1e-12 x n).
glm::dvec3 inPlane(const glm::dvec3& n, const glm::dvec3& x, double scale) {
  const glm::dvec3 p = x - glm::dot(n, x) * n;
  return glm::length(p) > 1e-6 * scale ? unitOrZero(p) : glm::dvec3(0.0);
}

// The unit tangent of a triangle corner: dp/du of the triangle (from its edges and the normal map's UVs)
// projected into the plane of the vertex normal, and the handedness of (t, dp/dv) about that normal.
struct CornerTangents {
  std::vector<glm::dvec3> t;  // per corner (3 per triangle), 0 where the triangle's UVs are degenerate
  std::vector<int8_t> sign;   // per corner: +1, -1, or 0 (no tangent)
  std::vector<double> angle;  // per corner: its angle in the triangle (MikkTSpace's weight)
};

CornerTangents cornerTangents(const Primitive& prim, const std::vector<glm::dvec2>& uv) {
  const std::vector<uint32_t>& idx = prim.indices;
  CornerTangents c{std::vector<glm::dvec3>(idx.size(), glm::dvec3(0.0)), std::vector<int8_t>(idx.size(), 0),
                   std::vector<double>(idx.size(), 0.0)};
  for (size_t f = 0; f + 2 < idx.size(); f += 3) {
    glm::dvec3 p[3];
    glm::dvec2 q[3];
    for (int k = 0; k < 3; ++k) p[k] = glm::dvec3(prim.vertices[idx[f + k]].position), q[k] = uv[idx[f + k]];
    const glm::dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const glm::dvec2 d1 = q[1] - q[0], d2 = q[2] - q[0];
    const double det = d1.x * d2.y - d2.x * d1.y;
    // UVs of (nearly) zero area: dp/du is undefined (or rounding noise) on this triangle.
    if (!(std::abs(det) > 1e-9 * glm::length(d1) * glm::length(d2))) continue;
    const glm::dvec3 dpdu = (e1 * d2.y - e2 * d1.y) / det, dpdv = (e2 * d1.x - e1 * d2.x) / det;
    if (!fitsFloat(dpdu) || !fitsFloat(dpdv)) continue;
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3 n(prim.vertices[idx[f + k]].normal);
      const glm::dvec3 t = inPlane(n, dpdu, glm::length(dpdu));
      if (t == glm::dvec3(0.0)) continue;
      const glm::dvec3 a = p[(k + 1) % 3] - p[k], b = p[(k + 2) % 3] - p[k];
      c.t[f + k] = t;
      c.sign[f + k] = glm::dot(glm::cross(n, t), dpdv) < 0.0 ? -1 : 1;
      c.angle[f + k] = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
    }
  }
  return c;
}

// Some unit vector perpendicular to the unit n (Duff et al.'s frame, as kernel.glsl's frameFromAxis).
glm::dvec3 anyPerpendicular(const glm::dvec3& n) {
  const double s = n.z >= 0.0 ? 1.0 : -1.0, a = -1.0 / (s + n.z);
  return glm::normalize(glm::dvec3(1.0 + s * n.x * n.x * a, s * n.x * n.y * a, -s * n.x));
}

// Per vertex and handedness (0: +1, 1: -1), the angle-weighted sum of its corners' tangents.
struct TangentSums {
  std::vector<glm::dvec3> sum[2];
  std::vector<double> weight[2];
  std::vector<uint32_t> firstCorner[2];  // a corner of the side, for a sum that cancels
};

TangentSums sumTangents(const Primitive& prim, const CornerTangents& c) {
  TangentSums s;
  for (int h = 0; h < 2; ++h) {
    s.sum[h].assign(prim.vertices.size(), glm::dvec3(0.0));
    s.weight[h].assign(prim.vertices.size(), 0.0);
    s.firstCorner[h].assign(prim.vertices.size(), UINT32_MAX);
  }
  for (size_t k = 0; k < prim.indices.size(); ++k) {
    if (!c.sign[k]) continue;
    const int h = c.sign[k] < 0 ? 1 : 0;
    const double w = std::max(c.angle[k], 1e-12);  // a sliver corner still counts
    s.sum[h][prim.indices[k]] += w * c.t[k];
    s.weight[h][prim.indices[k]] += w;
    if (s.firstCorner[h][prim.indices[k]] == UINT32_MAX) s.firstCorner[h][prim.indices[k]] = uint32_t(k);
  }
  return s;
}

// The tangent of vertex v on side h from its sums (a sum that cancels takes one corner's own tangent).
glm::dvec3 sideTangent(const Primitive& prim, const CornerTangents& c, const TangentSums& s, uint32_t v, int h) {
  const glm::dvec3 n(prim.vertices[v].normal);
  glm::dvec3 t = inPlane(n, s.sum[h][v], s.weight[h][v]);
  if (t != glm::dvec3(0.0)) return t;
  const uint32_t k = s.firstCorner[h][v];
  return k != UINT32_MAX ? c.t[k] : anyPerpendicular(n);
}

// MikkTSpace-style tangents (the glTF default when TANGENT is absent): per corner the triangle's dp/du in the
// plane of the vertex normal, weighted by the corner's angle and summed per vertex. A vertex whose corners
// disagree in handedness (a mirrored UV seam) is split, each copy keeping its side's corners; a vertex with
// no usable corner gets some frame about its normal (the normal map then still tilts it, consistently).
void generateTangents(Primitive& prim, const std::vector<glm::dvec2>& uv, Repairs& rep) {
  const CornerTangents c = cornerTangents(prim, uv);
  const TangentSums s = sumTangents(prim, c);
  const size_t n = prim.vertices.size();
  prim.tangents.assign(n, glm::vec4(0.0f));
  std::vector<int> keep(n, 0);                  // the side the vertex itself keeps
  std::vector<uint32_t> copyOf(n, UINT32_MAX);  // the split-off copy for the other side
  for (uint32_t v = 0; v < n; ++v) {
    const bool plus = s.weight[0][v] > 0.0, minus = s.weight[1][v] > 0.0;
    if (!plus && !minus) {
      rep.madeUpTangents++;
      prim.tangents[v] = glm::vec4(glm::vec3(anyPerpendicular(glm::dvec3(prim.vertices[v].normal))), 1.0f);
      continue;
    }
    keep[v] = s.weight[1][v] > s.weight[0][v] ? 1 : 0;
    prim.tangents[v] = glm::vec4(glm::vec3(sideTangent(prim, c, s, v, keep[v])), keep[v] ? -1.0f : 1.0f);
    if (plus && minus) {
      rep.splitVertices++;
      copyOf[v] = uint32_t(prim.vertices.size());
      const Vertex copy = prim.vertices[v];
      prim.vertices.push_back(copy);
      if (!prim.uv1.empty()) prim.uv1.push_back(prim.uv1[v]);
      const int other = 1 - keep[v];
      prim.tangents.push_back(glm::vec4(glm::vec3(sideTangent(prim, c, s, v, other)), other ? -1.0f : 1.0f));
    }
  }
  for (size_t k = 0; k < prim.indices.size(); ++k) {
    const uint32_t v = prim.indices[k];
    if (c.sign[k] && copyOf[v] != UINT32_MAX && (c.sign[k] < 0 ? 1 : 0) != keep[v]) prim.indices[k] = copyOf[v];
  }
}

// TANGENT from the file (world space, per vertex): made perpendicular to the final normal and unit; a
// zero-length, non-finite or normal-parallel one is replaced by the generated tangent of its vertex.
void fileTangents(Primitive& prim, const std::vector<glm::dvec4>& world, const std::vector<glm::dvec2>& uv,
                  Repairs& rep) {
  const size_t n = prim.vertices.size();
  prim.tangents.assign(n, glm::vec4(0.0f));
  std::vector<uint32_t> bad;
  for (uint32_t v = 0; v < n; ++v) {
    const glm::dvec3 nrm(prim.vertices[v].normal), t(world[v]);
    const glm::dvec3 tp = t - glm::dot(nrm, t) * nrm;
    // Within 1e-3 rad of the normal (or zero, or NaN): no direction left in the tangent plane.
    const bool ok = fitsFloat(t) && std::isfinite(world[v].w) && glm::length(tp) > 1e-3 * glm::length(t);
    if (ok) prim.tangents[v] = glm::vec4(glm::vec3(unitOrZero(tp)), float(world[v].w));
    else bad.push_back(v);
  }
  if (bad.empty()) return;
  rep.badTangents += bad.size();
  const CornerTangents c = cornerTangents(prim, uv);
  const TangentSums s = sumTangents(prim, c);
  for (uint32_t v : bad) {
    const int h = s.weight[1][v] > s.weight[0][v] ? 1 : 0;
    prim.tangents[v] = glm::vec4(glm::vec3(sideTangent(prim, c, s, v, h)), h ? -1.0f : 1.0f);
  }
}

// The file's tangents are along +u, +v of TEXCOORD_0; a normal texture with a KHR_texture_transform reads
// its map at uv' = A uv + c, so its frame is dp/du' = (dp/du, dp/dv) A^-1 (with |dp/du| = |dp/dv|, the
// conformal mapping normal-map bakers assume): rotated with the texture, mirrored with a negative scale.
void transformTangents(Primitive& prim, const UvTransform& uvT) {
  const double a = uvT.row0.x, b = uvT.row0.y, c = uvT.row1.x, d = uvT.row1.y;
  const double det = a * d - b * c;
  if ((a == 1.0 && b == 0.0 && c == 0.0 && d == 1.0) || !(std::abs(det) > 0.0)) return;
  // A^-1 = (d, -b; -c, a) / det: columns give dp/du' and dp/dv' in the (t, bitangent) basis.
  for (size_t v = 0; v < prim.tangents.size(); ++v) {
    const glm::dvec3 n(prim.vertices[v].normal), t(prim.tangents[v]);
    const double w = prim.tangents[v].w;
    const glm::dvec3 bt = w * glm::cross(n, t);
    const glm::dvec3 tu = (d * t - c * bt) / det, tv = (-b * t + a * bt) / det;
    const glm::dvec3 u = unitOrZero(tu);
    if (u == glm::dvec3(0.0)) continue;
    prim.tangents[v] = glm::vec4(glm::vec3(u), glm::dot(glm::cross(n, u), tv) < 0.0 ? -1.0f : 1.0f);
  }
}

// The tangents of a normal-mapped instance, along the normal map's UV set (TEXCOORD_1 where it names that
// and the primitive has it, else TEXCOORD_0); false when it has no UVs (then it is drawn without its map).
bool addTangents(Primitive& prim, const std::vector<glm::dvec4>& file, const gltf::SlotUse& normal, Repairs& rep) {
  const bool second = normal.set == 1 && !prim.uv1.empty();
  if (!second && !prim.hasUv) {
    rep.normalMapNoUv++;
    return false;
  }
  // The raw UVs: the generated tangents replacing bad file tangents use them, as the file's do.
  std::vector<glm::dvec2> raw(prim.vertices.size()), uv(prim.vertices.size());
  for (size_t v = 0; v < raw.size(); ++v) {
    raw[v] = glm::dvec2(second ? prim.uv1[v] : prim.vertices[v].uv);
    uv[v] = glm::dvec2(normal.uv.apply(glm::vec2(raw[v])));
  }
  if (file.empty()) {
    rep.generatedTangents++;
    generateTangents(prim, uv, rep);
  } else {
    fileTangents(prim, file, raw, rep);
    transformTangents(prim, normal.uv);
  }
  return true;
}

// ---------------------------------------------------------------- the node hierarchy

std::string localMatrix(const tinygltf::Node& node, int index, glm::dmat4* out) {
  std::string who = "node " + std::to_string(index);
  if (!node.matrix.empty()) {
    if (node.matrix.size() != 16) return who + " matrix has " + str(node.matrix.size()) + " values (expected 16)";
    *out = glm::make_mat4(node.matrix.data());  // both column-major
    return "";
  }
  for (auto [values, want, name] :
       {std::tuple{&node.translation, size_t(3), "translation"}, std::tuple{&node.rotation, size_t(4), "rotation"},
        std::tuple{&node.scale, size_t(3), "scale"}}) {
    if (!values->empty() && values->size() != want)
      return who + " " + name + " has " + str(values->size()) + " values (expected " + str(want) + ")";
  }
  glm::dmat4 m(1.0);
  if (!node.translation.empty()) m = glm::translate(m, glm::make_vec3(node.translation.data()));
  if (!node.rotation.empty()) {
    const std::vector<double>& r = node.rotation;
    glm::dquat q(r[3], r[0], r[1], r[2]);  // glTF stores x, y, z, w
    double len = glm::length(q);
    m = m * (len > 0.0 && std::isfinite(len) ? glm::mat4_cast(q / len) : glm::dmat4(NAN));
  }
  if (!node.scale.empty()) m = glm::scale(m, glm::make_vec3(node.scale.data()));
  *out = m;
  return "";
}

using NodeVisitor = std::function<std::string(int node, const glm::dmat4& world)>;

// The nodes to start from: the default scene, else scene 0, else every node that is nobody's child.
std::string sceneRoots(const tinygltf::Model& m, std::vector<int>* roots) {
  if (!m.scenes.empty()) {
    int s = m.defaultScene < 0 ? 0 : m.defaultScene;
    if (m.defaultScene < -1 || size_t(s) >= m.scenes.size())
      return "the default scene " + std::to_string(m.defaultScene) + " does not exist (there are " +
             str(m.scenes.size()) + ")";
    *roots = m.scenes[size_t(s)].nodes;
    return "";
  }
  std::vector<uint8_t> isChild(m.nodes.size(), 0);
  for (size_t i = 0; i < m.nodes.size(); ++i)
    for (int c : m.nodes[i].children) {
      if (c < 0 || size_t(c) >= m.nodes.size())
        return "node " + str(i) + " has child " + std::to_string(c) + ", which does not exist";
      isChild[size_t(c)] = 1;
    }
  for (size_t i = 0; i < m.nodes.size(); ++i)
    if (!isChild[i]) roots->push_back(int(i));
  if (roots->empty() && !m.nodes.empty()) return "node cycle: every node has a parent";
  return "";
}

// Visits every node instance depth-first with its world matrix (double precision). A node may have several
// parents (instancing), but reaching a node that is already on the current path is a cycle.
std::string walkScene(const tinygltf::Model& m, const GltfLimits& limits, const NodeVisitor& visit) {
  std::vector<int> roots;
  std::string problem = sceneRoots(m, &roots);
  if (!problem.empty()) return problem;
  struct Frame {
    int node;
    glm::dmat4 world;
    size_t next;
  };
  std::vector<Frame> path;
  std::vector<uint8_t> onPath(m.nodes.size(), 0);
  long long instances = 0;
  auto enter = [&](int node, const glm::dmat4& parent, int parentNode) -> std::string {
    if (node < 0 || size_t(node) >= m.nodes.size())
      return (parentNode < 0 ? "the scene lists node " : "node " + std::to_string(parentNode) + " has child ") +
             std::to_string(node) + ", which does not exist (there are " + str(m.nodes.size()) + ")";
    if (onPath[size_t(node)])
      return "node cycle: node " + std::to_string(node) + " is its own ancestor (via node " +
             std::to_string(parentNode) + ")";
    if (int(path.size()) >= limits.maxNodeDepth)
      return "the node hierarchy is deeper than " + std::to_string(limits.maxNodeDepth) + " levels";
    if (++instances > kMaxNodeInstances) return "more than " + str(kMaxNodeInstances) + " node instances";
    glm::dmat4 local;
    std::string bad = localMatrix(m.nodes[size_t(node)], node, &local);
    if (!bad.empty()) return bad;
    onPath[size_t(node)] = 1;
    path.push_back({node, parent * local, 0});
    return visit(node, path.back().world);
  };
  for (int root : roots) {
    if (!(problem = enter(root, glm::dmat4(1.0), -1)).empty()) return problem;
    while (!path.empty()) {
      Frame& top = path.back();
      const std::vector<int>& children = m.nodes[size_t(top.node)].children;
      if (top.next < children.size()) {
        int child = children[top.next++];
        glm::dmat4 world = top.world;  // `top` dangles once enter() pushes
        if (!(problem = enter(child, world, top.node)).empty()) return problem;
      } else {
        onPath[size_t(top.node)] = 0;
        path.pop_back();
      }
    }
  }
  return "";
}

// ---------------------------------------------------------------- the whole load

// The extensions a file may require: all change only how data is read, or how a material is read.
bool supportedExtension(const std::string& ext) {
  return ext == "KHR_texture_transform" || ext == "KHR_mesh_quantization" || ext == gltf::kDracoExtension ||
         ext == gltf::kMeshoptExtension || ext == "KHR_materials_pbrSpecularGlossiness";
}

// Builds the scene's primitives node by node (walkScene's visitor).
class SceneBuilder {
 public:
  SceneBuilder(const tinygltf::Model& m, const Parsed& parsed, const GltfLimits& limits, const SceneContent& content,
               Scene* scene, Repairs& rep)
      : m_(m),
        limits_(limits),
        scene_(*scene),
        rep_(rep),
        materials_(m, parsed.sandbox.problems, limits, content, *scene, rep.notes),
        geometry_(m, limits, rep) {
    for (const auto* list : {&m.extensionsUsed, &m.extensionsRequired})
      for (const std::string& ext : *list) ro_.quantized |= ext == "KHR_mesh_quantization";
  }

  std::string visit(int nodeIndex, const glm::dmat4& world) {
    const tinygltf::Node& node = m_.nodes[size_t(nodeIndex)];
    if (node.camera < -1 || node.camera >= int(m_.cameras.size()))  // tinygltf 2.7 does not check it
      return "node " + std::to_string(nodeIndex) + " refers to camera " + std::to_string(node.camera) + " (there are " +
             str(m_.cameras.size()) + ")";
    if (node.camera >= 0) addCamera(nodeIndex, node, world);
    if (node.mesh < -1 || node.mesh >= int(m_.meshes.size()))
      return "node " + std::to_string(nodeIndex) + " refers to mesh " + std::to_string(node.mesh) + " (there are " +
             str(m_.meshes.size()) + ")";
    if (node.mesh < 0) return "";
    std::string bad = transformProblem(world);
    if (!bad.empty()) {
      if (rep_.degenerate++ == 0) rep_.firstDegenerate = bad + " at node " + std::to_string(nodeIndex);
      return "";
    }
    std::vector<Primitive> built;  // committed only if no primitive of the mesh overflows
    for (size_t k = 0; k < m_.meshes[size_t(node.mesh)].primitives.size(); ++k) {
      Primitive prim;
      bool overflow = false;
      std::string problem = instance(node.mesh, k, world, &prim, &overflow);
      if (!problem.empty()) return "mesh " + std::to_string(node.mesh) + " primitive " + str(k) + ": " + problem;
      if (overflow) {
        rep_.overflow++;
        return "";
      }
      if (!prim.indices.empty()) built.push_back(std::move(prim));
    }
    return commit(built);
  }

 private:
  // The camera of node `nodeIndex` in world space: its -Z the view direction, +Y up. A camera whose lens or
  // transform cannot give a view is skipped with a note, not refused (the model still draws).
  void addCamera(int nodeIndex, const tinygltf::Node& node, const glm::dmat4& world) {
    const tinygltf::Camera& c = m_.cameras[size_t(node.camera)];
    const std::string who = "camera " + std::to_string(node.camera) + " (node " + std::to_string(nodeIndex) + ")";
    if (scene_.cameras.size() >= kMaxCameras) {
      if (!camerasCapped_) rep_.notes.push_back("more than " + str(kMaxCameras) + " cameras: the rest skipped");
      camerasCapped_ = true;
      return;
    }
    SceneCamera out;
    out.name = !c.name.empty() ? c.name : !node.name.empty() ? node.name : "camera " + std::to_string(node.camera);
    if (out.name.size() > 64) out.name = out.name.substr(0, 61) + "...";
    const glm::dvec3 eye(world[3]), forward(-world[2]), up(world[1]);
    const glm::dvec3 upOrtho = up - forward * (glm::dot(up, forward) / glm::dot(forward, forward));
    const bool finite = fitsFloat(eye) && fitsFloat(forward) && fitsFloat(up);
    if (!finite || glm::length(forward) < 1e-12 || glm::length(upOrtho) < 1e-12 * glm::length(up)) {
      rep_.notes.push_back(who + ": degenerate node transform: camera skipped");
      return;
    }
    out.eye = eye;
    out.forward = glm::normalize(forward);
    out.up = glm::normalize(upOrtho);
    if (c.type == "perspective") {
      const double yfov = c.perspective.yfov;
      if (!(yfov > 0.0 && yfov < glm::pi<double>())) {
        rep_.notes.push_back(who + ": yfov " + std::to_string(yfov) + " is not in (0, pi): camera skipped");
        return;
      }
      out.yfovDeg = glm::degrees(yfov);
    } else if (c.type == "orthographic") {
      const double ymag = c.orthographic.ymag;
      if (!(std::isfinite(ymag) && ymag != 0.0)) {
        rep_.notes.push_back(who + ": ymag " + std::to_string(ymag) +
                             " is not a finite non-zero number: camera skipped");
        return;
      }
      out.orthographic = true;
      out.ymag = std::abs(ymag);
    } else {
      rep_.notes.push_back(who + ": type " + quoteText(c.type) +
                           " is neither perspective nor orthographic: camera skipped");
      return;
    }
    scene_.cameras.push_back(std::move(out));
  }

  // Primitive k of `mesh` in world space (no indices: nothing to draw); *overflow: a vertex overflows float.
  std::string instance(int mesh, size_t k, const glm::dmat4& world, Primitive* prim, bool* overflow) {
    const tinygltf::Primitive& p = m_.meshes[size_t(mesh)].primitives[k];
    u64 count = 0;
    std::string problem = materials_.check(p.material);
    if (problem.empty()) problem = triangleCount(m_, p, &count);
    if (!problem.empty()) return problem;
    if (__builtin_add_overflow(triangles_, count, &triangles_) || triangles_ > triangleCap(limits_))
      return "the scene has more than " + str(triangleCap(limits_)) + " triangles (the limit)";
    gltf::SlotUse normal;
    ReadOptions pro = ro_;
    pro.tangents = materials_.wantsNormalMap(p.material, &normal);
    pro.uv1 = materials_.readsUv1(p.material);
    const LocalPrim* local = nullptr;
    if (!(problem = geometry_.get(mesh, k, pro, &local)).empty()) return problem;
    if (local->skip) return "";
    std::vector<glm::dvec4> tangents;
    if (!buildInstance(*local, world, rep_, prim, pro.tangents ? &tangents : nullptr)) {
      *overflow = true;
      return "";
    }
    if (prim->indices.empty()) {
      rep_.dropped++;
      return "";
    }
    if (pro.tangents) addTangents(*prim, tangents, normal, rep_);
    prim->material = p.material;  // glTF index until committed
    return "";
  }

  std::string commit(std::vector<Primitive>& built) {
    for (Primitive& prim : built) {
      std::string problem = materials_.convert(prim.material, &prim.material);
      if (!problem.empty()) return problem;
      const Material* mat = prim.material >= 0 ? &scene_.materials[size_t(prim.material)] : nullptr;
      // Tangents only where the converted material kept its normal map (a texture without a source does not),
      // the second UV set only where one of its textures reads it.
      if (!mat || mat->normalTexture < 0) prim.tangents.clear();
      if (!mat || !mat->readsUv1()) prim.uv1.clear();
      else if (prim.uv1.empty()) rep_.noUv1++;
      scene_.primitives.push_back(std::move(prim));
    }
    return "";
  }

  const tinygltf::Model& m_;
  const GltfLimits& limits_;
  Scene& scene_;
  Repairs& rep_;
  gltf::MaterialConverter materials_;
  Geometry geometry_;
  ReadOptions ro_;
  u64 triangles_ = 0;
  bool camerasCapped_ = false;
};

std::string buildScene(Parsed& parsed, const GltfLimits& limits, const SceneContent& content, Scene* scene,
                       Repairs& rep) {
  tinygltf::Model& m = parsed.model;
  for (const std::string& ext : m.extensionsRequired)
    if (!supportedExtension(ext)) return "requires the unsupported extension " + quoteText(ext);
  std::string problem = gltf::decompressMeshopt(m, parsed.fallbackBuffers, limits);
  if (problem.empty()) problem = gltf::validateStructure(m, limits);
  if (!problem.empty()) return problem;
  scene->content = content;
  SceneBuilder builder(m, parsed, limits, content, scene, rep);
  return walkScene(m, limits, [&](int node, const glm::dmat4& world) { return builder.visit(node, world); });
}

Result<Scene> loadChecked(const std::string& path, const GltfLimits& limits, std::vector<std::string>* opened,
                          const SceneContent& content) {
  auto fail = [&](const std::string& cause) { return Result<Scene>::fail(path + ": " + oneLine(cause)); };
  const std::string ext = lowerExtension(path);
  if (ext != ".gltf" && ext != ".glb")
    return fail("unsupported file extension " + quoteText(ext) + " (expected .gltf or .glb)");
  auto parsed = std::make_unique<Parsed>();
  std::vector<std::string> read;  // the scene's sourceFiles
  if (!opened) opened = &read;
  const size_t firstOpened = opened->size();
  std::string problem = parseModel(path, ext == ".glb", limits, content, opened, parsed.get());
  if (!problem.empty()) return fail(problem);
  Scene scene;
  scene.name = fs::path(path).filename().string();
  Repairs rep;
  problem = buildScene(*parsed, limits, content, &scene, rep);
  if (!problem.empty()) return fail(problem);
  updateBounds(scene);
  rep.report(scene.name, scene.warnings, scene.primitives.empty());
  for (size_t i = firstOpened; i < opened->size(); ++i)
    if (std::find(scene.sourceFiles.begin(), scene.sourceFiles.end(), (*opened)[i]) == scene.sourceFiles.end())
      scene.sourceFiles.push_back((*opened)[i]);
  return Result<Scene>::ok(std::move(scene));
}

}  // namespace

Result<Scene> loadGltf(const std::string& path, const GltfLimits& limits, std::vector<std::string>* openedFiles,
                       const SceneContent& content) {
  try {
    return loadChecked(path, limits, openedFiles, content);
  } catch (const std::bad_alloc&) {
    return Result<Scene>::fail(path + ": out of memory");
  } catch (const std::exception& e) { return Result<Scene>::fail(path + ": " + oneLine(e.what())); } catch (...) {
    return Result<Scene>::fail(path + ": unexpected error");
  }
}

}  // namespace diffenv
