// fuzz_meshopt.cpp — libFuzzer target for the EXT_meshopt_compression decoder (gltf::decompressMeshopt,
// libmeshoptimizer): bytes -> one compressed bufferView of a glTF model built in memory, so every input
// reaches the decoder and its filters. Input: mode (ATTRIBUTES, TRIANGLES, INDICES: byte % 3), filter
// (NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL: byte % 4), byteStride - 1, u16 count, flags (bit 0: the
// bufferView repeats byteStride), then the compressed bytes; the view reads a fallback buffer without data.
// Seeds: codec_seeds.py cuts them from tests/data/gltf/meshopt.glb. Checked beyond ASan/UBSan: an error is
// one line with a cause; on success the view points at a new buffer of exactly byteStride x count bytes.
#include <cstdint>
#include <string>
#include <vector>

#include "renderer/io/gltf_compression.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace diffenv;
  constexpr size_t kHeader = 6;
  if (size < kHeader) return 0;
  const char* modes[] = {"ATTRIBUTES", "TRIANGLES", "INDICES"};
  const char* filters[] = {"NONE", "OCTAHEDRAL", "QUATERNION", "EXPONENTIAL"};
  const int stride = int(data[2]) + 1, count = int(data[3] | data[4] << 8);
  tinygltf::Model m;
  m.buffers.emplace_back().data.assign(data + kHeader, data + size);
  m.buffers.emplace_back();  // the fallback: no data
  tinygltf::BufferView view;
  view.buffer = 1;
  view.byteLength = size_t(stride) * size_t(count);
  if (data[5] & 1) view.byteStride = size_t(stride);
  tinygltf::Value::Object ext;
  ext["buffer"] = tinygltf::Value(0);
  ext["byteLength"] = tinygltf::Value(int(size - kHeader));
  ext["byteStride"] = tinygltf::Value(stride);
  ext["count"] = tinygltf::Value(count);
  ext["mode"] = tinygltf::Value(std::string(modes[data[0] % 3]));
  if (data[1] % 4) ext["filter"] = tinygltf::Value(std::string(filters[data[1] % 4]));
  view.extensions[gltf::kMeshoptExtension] = tinygltf::Value(ext);
  m.bufferViews.push_back(view);

  GltfLimits limits;
  limits.maxBufferBytes = 1 << 20;
  const std::string error = gltf::decompressMeshopt(m, {1}, limits);
  if (!error.empty()) {
    if (error.find('\n') != std::string::npos || error.size() < 8) fuzz::broken("bad error", error);
    return 0;
  }
  const tinygltf::BufferView& v = m.bufferViews[0];
  if (v.buffer != 2 || m.buffers.size() != 3 || v.byteOffset != 0)
    fuzz::broken("decoded view", "not pointed at a new buffer");
  if (m.buffers[2].data.size() != size_t(stride) * size_t(count))
    fuzz::broken("decoded size", std::to_string(m.buffers[2].data.size()));
  return 0;
}
