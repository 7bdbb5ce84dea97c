// fuzz_draco.cpp — libFuzzer target for the KHR_draco_mesh_compression decoder (gltf::decodeDraco, libdraco):
// bytes -> a Draco stream in a glTF model built in memory, so every input reaches the decoder (fuzz_gltf
// reaches it only through JSON that survives its mutations). Input: u16 points, u16 index count (the
// accessors' counts), a mask of the attributes the primitive lists (bit 0 NORMAL, 1 TEXCOORD_0, 2 TEXCOORD_1,
// 3 an indices accessor), the four Draco attribute ids (POSITION, NORMAL, TEXCOORD_0, TEXCOORD_1), then the
// stream. Seeds: codec_seeds.py cuts them from tests/data/gltf/draco.glb. Checked beyond ASan/UBSan: an
// error is one line with a cause; a decoded primitive has every attribute at the accessor's point count and
// component count, and 3 per face indices, each below the point count.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "renderer/io/gltf_compression.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

using namespace diffenv;

constexpr size_t kHeader = 9;
constexpr unsigned long long kMaxPoints = 1 << 16;

int accessor(tinygltf::Model& m, const char* type, int componentType, size_t count) {
  tinygltf::Accessor a;
  a.type = std::string(type) == "SCALAR" ? TINYGLTF_TYPE_SCALAR
           : std::string(type) == "VEC2" ? TINYGLTF_TYPE_VEC2
                                         : TINYGLTF_TYPE_VEC3;
  a.componentType = componentType;
  a.count = count;
  m.accessors.push_back(a);
  return int(m.accessors.size()) - 1;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < kHeader) return 0;
  const size_t points = size_t(data[0] | data[1] << 8), indexCount = size_t(data[2] | data[3] << 8);
  const unsigned mask = data[4];
  tinygltf::Model m;
  m.buffers.emplace_back().data.assign(data + kHeader, data + size);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteLength = size - kHeader;
  m.bufferViews.push_back(view);

  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Value::Object ids;
  const char* semantics[] = {"POSITION", "NORMAL", "TEXCOORD_0", "TEXCOORD_1"};
  const char* types[] = {"VEC3", "VEC3", "VEC2", "VEC2"};
  for (int k = 0; k < 4; ++k) {
    if (k > 0 && !(mask & (1u << (k - 1)))) continue;
    p.attributes[semantics[k]] = accessor(m, types[k], TINYGLTF_COMPONENT_TYPE_FLOAT, points);
    ids[semantics[k]] = tinygltf::Value(int(data[5 + k]));
  }
  if (mask & 8u) p.indices = accessor(m, "SCALAR", TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, indexCount);
  tinygltf::Value::Object ext;
  ext["bufferView"] = tinygltf::Value(0);
  ext["attributes"] = tinygltf::Value(ids);
  p.extensions[gltf::kDracoExtension] = tinygltf::Value(ext);

  gltf::DracoPrimitive out;
  const std::vector<std::string> wanted(semantics, semantics + 4);
  const std::string error = gltf::decodeDraco(m, p, wanted, kMaxPoints, &out);
  if (!error.empty()) {
    if (error.find('\n') != std::string::npos || error.size() < 8) fuzz::broken("bad error", error);
    return 0;
  }
  for (const auto& [semantic, values] : out.attributes) {
    const size_t components = semantic == "POSITION" || semantic == "NORMAL" ? 3 : 2;
    if (values.size() != points * components) fuzz::broken("attribute size", semantic);
  }
  if (!out.attributes.count("POSITION")) fuzz::broken("no POSITION", "decoded without it");
  if (out.indices.size() % 3 || ((mask & 8u) && out.indices.size() != indexCount))
    fuzz::broken("index count", std::to_string(out.indices.size()));
  for (uint32_t i : out.indices)
    if (i >= points) fuzz::broken("index out of range", std::to_string(i));
  return 0;
}
