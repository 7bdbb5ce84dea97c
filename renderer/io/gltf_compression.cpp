// gltf_compression.cpp — Draco and meshopt decoding of glTF geometry: rules and counts checked, then the libraries.
#include "renderer/io/gltf_compression.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <memory>

#include <draco/compression/decode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/mesh/mesh.h>
#include <meshoptimizer.h>

#include "renderer/io/gltf_validate.h"

namespace diffenv::gltf {
namespace {

using u64 = unsigned long long;

std::string str(u64 v) { return std::to_string(v); }

const tinygltf::Value* member(const tinygltf::Value& object, const char* key) {
  return object.IsObject() && object.Has(key) ? &object.Get(key) : nullptr;
}

// A whole number in [lo, hi] (prescanJson made sure the extension's integers fit tinygltf's int).
bool whole(const tinygltf::Value* v, double lo, double hi, u64* out) {
  if (!v || !v->IsNumber()) return false;
  const double d = v->GetNumberAsDouble();
  if (!(d >= lo && d <= hi) || d != std::floor(d)) return false;
  *out = u64(d);
  return true;
}

std::string oneLine(std::string s) {
  for (char& c : s)
    if ((unsigned char)c < 0x20) c = ' ';
  return s.size() > 120 ? s.substr(0, 120) + "..." : s;
}

// ---------------------------------------------------------------- KHR_draco_mesh_compression

std::unique_ptr<draco::Mesh> decodeMesh(const unsigned char* data, size_t size, const std::string& who,
                                        std::string* problem) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char*>(data), size);
  auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
  if (!type.ok()) {
    *problem = who + " is not a Draco stream (" + oneLine(type.status().error_msg_string()) + ")";
    return nullptr;
  }
  if (type.value() != draco::TRIANGULAR_MESH) {
    *problem = who + " holds a point cloud, not a triangle mesh";
    return nullptr;
  }
  draco::Decoder decoder;
  auto mesh = decoder.DecodeMeshFromBuffer(&buffer);
  if (!mesh.ok() || !mesh.value()) {
    *problem = who + " cannot be decoded (" + (mesh.ok() ? "no mesh" : oneLine(mesh.status().error_msg_string())) +
               "): truncated or corrupt";
    return nullptr;
  }
  return std::move(mesh).value();
}

// One decoded attribute as floats, `components` per point, after checking it against its accessor.
std::string dracoAttribute(const draco::Mesh& mesh, u64 id, const tinygltf::Accessor& accessor, const std::string& who,
                           std::vector<float>* out) {
  const draco::PointAttribute* a = id <= UINT32_MAX ? mesh.GetAttributeByUniqueId(uint32_t(id)) : nullptr;
  if (!a) return who + " names Draco attribute " + str(id) + ", which the stream does not hold";
  const int components = componentsOf(accessor.type);
  if (components < 1 || components > 4 || a->num_components() != components)
    return who + " decodes " + str(a->num_components()) + " component(s) per point, its accessor has " +
           str(u64(components));
  const u64 points = mesh.num_points();
  if (!a->is_mapping_identity() && a->indices_map_size() < points)
    return who + " maps " + str(a->indices_map_size()) + " of the " + str(points) + " points";
  out->assign(size_t(points) * size_t(components), 0.0f);
  for (u64 i = 0; i < points; ++i) {
    const draco::AttributeValueIndex v = a->mapped_index(draco::PointIndex(uint32_t(i)));
    if (v.value() >= a->size() || !a->ConvertValue<float>(v, int8_t(components), &(*out)[size_t(i) * components]))
      return who + " has no value for point " + str(i);
  }
  return "";
}

std::string dracoFaces(const draco::Mesh& mesh, const tinygltf::Model& m, int indices, const std::string& who,
                       std::vector<uint32_t>* out) {
  const u64 faces = mesh.num_faces(), points = mesh.num_points();
  if (indices >= 0 && size_t(indices) < m.accessors.size() && m.accessors[size_t(indices)].count != 3 * faces)
    return who + " decodes " + str(3 * faces) + " indices but the indices accessor has " +
           str(m.accessors[size_t(indices)].count);
  out->resize(size_t(3 * faces));
  for (u64 f = 0; f < faces; ++f) {
    const draco::Mesh::Face& face = mesh.face(draco::FaceIndex(uint32_t(f)));
    for (int k = 0; k < 3; ++k) {
      if (face[k].value() >= points) return who + " face " + str(f) + " refers to point " + str(face[k].value());
      (*out)[size_t(3 * f) + size_t(k)] = face[k].value();
    }
  }
  return "";
}

// ---------------------------------------------------------------- EXT_meshopt_compression

enum class Mode { Attributes, Triangles, Indices };
enum class Filter { None, Octahedral, Quaternion, Exponential };

struct Meshopt {
  u64 buffer = 0, offset = 0, length = 0, stride = 0, count = 0;
  Mode mode = Mode::Attributes;
  Filter filter = Filter::None;
};

bool parseEnum(const tinygltf::Value* v, std::initializer_list<const char*> names, int* out) {
  if (!v || !v->IsString()) return false;
  int i = 0;
  for (const char* name : names) {
    if (v->Get<std::string>() == name) {
      *out = i;
      return true;
    }
    ++i;
  }
  return false;
}

std::string parseMeshopt(const tinygltf::Value& ext, Meshopt* out) {
  if (!ext.IsObject()) return "is not an object";
  const double big = double(INT_MAX);
  if (!whole(member(ext, "buffer"), 0, big, &out->buffer)) return "buffer is not a buffer index";
  if (member(ext, "byteOffset") && !whole(member(ext, "byteOffset"), 0, big, &out->offset))
    return "byteOffset is not a non-negative integer";
  if (!whole(member(ext, "byteLength"), 0, big, &out->length)) return "byteLength is not a non-negative integer";
  if (!whole(member(ext, "byteStride"), 1, 256, &out->stride)) return "byteStride is not within 1..256";
  if (!whole(member(ext, "count"), 0, big, &out->count)) return "count is not a non-negative integer";
  int mode = 0, filter = 0;
  if (!parseEnum(member(ext, "mode"), {"ATTRIBUTES", "TRIANGLES", "INDICES"}, &mode))
    return "mode is not ATTRIBUTES, TRIANGLES or INDICES";
  if (member(ext, "filter") &&
      !parseEnum(member(ext, "filter"), {"NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL"}, &filter))
    return "filter is not NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL";
  out->mode = Mode(mode);
  out->filter = Filter(filter);
  return "";
}

// The extension's validity rules (and meshoptimizer's preconditions, which it asserts).
std::string meshoptRules(const Meshopt& e, const tinygltf::BufferView& view) {
  if (view.byteStride != 0 && view.byteStride != e.stride)
    return "byteStride " + str(e.stride) + " is not the bufferView's " + str(view.byteStride);
  if (view.byteLength != e.stride * e.count)
    return "byteStride x count = " + str(e.stride * e.count) + " is not the bufferView's byteLength " +
           str(view.byteLength);
  if (e.mode == Mode::Attributes && e.stride % 4 != 0) return "ATTRIBUTES with byteStride " + str(e.stride);
  if (e.mode != Mode::Attributes && e.stride != 2 && e.stride != 4)
    return "indices with byteStride " + str(e.stride) + " (must be 2 or 4)";
  if (e.mode == Mode::Triangles && e.count % 3 != 0) return "TRIANGLES with count " + str(e.count);
  if (e.mode != Mode::Attributes && e.filter != Filter::None) return "a filter on indices";
  if (e.filter == Filter::Octahedral && e.stride != 4 && e.stride != 8)
    return "OCTAHEDRAL with byteStride " + str(e.stride) + " (must be 4 or 8)";
  if (e.filter == Filter::Quaternion && e.stride != 8)
    return "QUATERNION with byteStride " + str(e.stride) + " (must be 8)";
  return "";
}

std::string decodeMeshopt(const Meshopt& e, const unsigned char* src, std::vector<unsigned char>* out) {
  out->assign(size_t(e.stride * e.count), 0);
  int rc = 0;
  if (e.mode == Mode::Attributes)
    rc = meshopt_decodeVertexBuffer(out->data(), size_t(e.count), size_t(e.stride), src, size_t(e.length));
  else if (e.mode == Mode::Triangles)
    rc = meshopt_decodeIndexBuffer(out->data(), size_t(e.count), size_t(e.stride), src, size_t(e.length));
  else rc = meshopt_decodeIndexSequence(out->data(), size_t(e.count), size_t(e.stride), src, size_t(e.length));
  if (rc != 0) return "data cannot be decoded (meshoptimizer error " + std::to_string(rc) + "): truncated or corrupt";
  if (e.filter == Filter::Octahedral) meshopt_decodeFilterOct(out->data(), size_t(e.count), size_t(e.stride));
  if (e.filter == Filter::Quaternion) meshopt_decodeFilterQuat(out->data(), size_t(e.count), size_t(e.stride));
  if (e.filter == Filter::Exponential) meshopt_decodeFilterExp(out->data(), size_t(e.count), size_t(e.stride));
  return "";
}

}  // namespace

int dracoIndices(const tinygltf::Primitive& p) {
  auto ext = p.extensions.find(kDracoExtension);
  const tinygltf::Value* moved = ext != p.extensions.end() ? member(ext->second, kDracoIndices) : nullptr;
  u64 index = 0;
  if (!moved) return p.indices;
  return whole(moved, 0, double(INT_MAX), &index) ? int(index) : -2;
}

std::string decodeDraco(const tinygltf::Model& m, const tinygltf::Primitive& p,
                        const std::vector<std::string>& semantics, unsigned long long maxPoints, DracoPrimitive* out) {
  const tinygltf::Value& ext = p.extensions.at(kDracoExtension);
  const std::string who = kDracoExtension;
  u64 view = 0;
  if (!whole(member(ext, "bufferView"), 0, double(INT_MAX), &view))
    return who + ".bufferView is not a bufferView index";
  const tinygltf::Value* ids = member(ext, "attributes");
  if (!ids || !ids->IsObject()) return who + ".attributes is not an object";
  if (p.mode != TINYGLTF_MODE_TRIANGLES) return who + " on a primitive of mode " + std::to_string(p.mode);
  out->indicesAccessor = dracoIndices(p);
  if (out->indicesAccessor < -1 || out->indicesAccessor >= int(m.accessors.size()))
    return "indices refers to accessor " + std::to_string(out->indicesAccessor) + " (there are " +
           str(m.accessors.size()) + ")";
  const unsigned char* data = nullptr;
  size_t size = 0;
  std::string problem = bufferViewBytes(m, int(view), &data, &size);
  if (!problem.empty()) return who + ": " + problem;
  const std::string stream = who + " stream (bufferView " + str(view) + ")";
  std::unique_ptr<draco::Mesh> mesh = decodeMesh(data, size, stream, &problem);
  if (!mesh) return problem;
  const u64 points = mesh->num_points();
  auto position = p.attributes.find("POSITION");
  if (position == p.attributes.end() || position->second < 0 || size_t(position->second) >= m.accessors.size())
    return who + " on a primitive without a POSITION accessor";
  if (m.accessors[size_t(position->second)].count != points || points > maxPoints)
    return stream + " decodes " + str(points) + " points but the POSITION accessor has " +
           str(m.accessors[size_t(position->second)].count) + (points > maxPoints ? " (or over the limit)" : "");
  for (const std::string& semantic : semantics) {
    // A semantic the stream holds but the primitive does not list is not read (COLLADA2GLTF wrote such files).
    u64 id = 0;
    auto accessor = p.attributes.find(semantic);
    if (!ids->Has(semantic) || accessor == p.attributes.end()) continue;
    if (!whole(&ids->Get(semantic), 0, double(INT_MAX), &id))
      return who + ".attributes." + semantic + " is not an attribute id";
    if (accessor->second < 0 || size_t(accessor->second) >= m.accessors.size())
      return who + " holds " + semantic + ", whose accessor " + std::to_string(accessor->second) + " does not exist";
    const tinygltf::Accessor& a = m.accessors[size_t(accessor->second)];
    if (a.count != points)
      return stream + " decodes " + str(points) + " points but the " + semantic + " accessor has " + str(a.count);
    problem = dracoAttribute(*mesh, id, a, stream + " " + semantic, &out->attributes[semantic]);
    if (!problem.empty()) return problem;
  }
  return dracoFaces(*mesh, m, out->indicesAccessor, stream, &out->indices);
}

std::string decompressMeshopt(tinygltf::Model& m, const std::vector<int>& fallbackBuffers, const GltfLimits& limits) {
  auto fallback = [&](u64 b) {
    return std::find(fallbackBuffers.begin(), fallbackBuffers.end(), int(b)) != fallbackBuffers.end();
  };
  u64 decoded = 0;
  for (size_t i = 0; i < m.bufferViews.size(); ++i) {
    tinygltf::BufferView& view = m.bufferViews[i];
    const std::string who = "bufferView " + str(i) + " " + kMeshoptExtension;
    auto it = view.extensions.find(kMeshoptExtension);
    if (it == view.extensions.end()) {
      if (view.buffer >= 0 && fallback(u64(view.buffer)))
        return "bufferView " + str(i) + " reads fallback buffer " + std::to_string(view.buffer) +
               ", which holds no data, without " + kMeshoptExtension;
      continue;
    }
    Meshopt e;
    std::string problem = parseMeshopt(it->second, &e);
    if (problem.empty()) problem = meshoptRules(e, view);
    if (!problem.empty()) return who + ": " + problem;
    if (e.buffer >= m.buffers.size() || fallback(e.buffer))
      return who + " reads buffer " + str(e.buffer) +
             (e.buffer < m.buffers.size() ? ", a fallback buffer" : ", which does not exist");
    if (e.offset + e.length > m.buffers[size_t(e.buffer)].data.size())
      return who + ": bytes " + str(e.offset) + " + " + str(e.length) + " run past the end of buffer " + str(e.buffer) +
             " (" + str(m.buffers[size_t(e.buffer)].data.size()) + " bytes)";
    if (e.stride * e.count > u64(limits.maxBufferBytes) || (decoded += e.stride * e.count) > u64(limits.maxBufferBytes))
      return who + " decodes to more than " + str(u64(limits.maxBufferBytes)) + " bytes (the limit)";
    tinygltf::Buffer out;
    problem = decodeMeshopt(e, m.buffers[size_t(e.buffer)].data.data() + e.offset, &out.data);
    if (!problem.empty()) return who + " " + problem;
    view.buffer = int(m.buffers.size());
    view.byteOffset = 0;
    m.buffers.push_back(std::move(out));
  }
  return "";
}

}  // namespace diffenv::gltf
