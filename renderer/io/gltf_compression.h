// gltf_compression.h — compressed glTF geometry (KHR_draco_mesh_compression, EXT_meshopt_compression), sizes checked.
#pragma once
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "renderer/io/gltf_loader.h"

// Every function returns "" on success or a one-line cause (without the file name). Decoding is untrusted
// input: every count and size from the file is checked before it is used.
namespace diffenv::gltf {

inline constexpr const char* kDracoExtension = "KHR_draco_mesh_compression";
inline constexpr const char* kMeshoptExtension = "EXT_meshopt_compression";

// A primitive's KHR_draco_mesh_compression stream, decoded (Draco, libdraco).
struct DracoPrimitive {
  using Attributes = std::map<std::string, std::vector<float>>;
  Attributes attributes;          // semantic -> per point, the accessor's component count of floats
  std::vector<uint32_t> indices;  // 3 per face, each below the point count (POSITION's accessor count)
  int indicesAccessor = -1;       // the primitive's indices accessor (prescanJson moved it: kDracoIndices), or -1
};

// The indices accessor of a primitive, also of a KHR_draco_mesh_compression one (prescanJson moved it:
// kDracoIndices); -1 without, -2 when the moved value is not an index.
int dracoIndices(const tinygltf::Primitive& p);

// Decodes the stream of primitive `p` (which has the extension) for those of `semantics` that the
// extension holds and the primitive lists. Refused: a malformed extension object, a bufferView out of
// bounds, a stream that is not a triangle mesh or does not decode (truncated, corrupt), a decoded attribute
// whose component count or point count differs from its accessor's (a lying count), a face count that is
// not the indices accessor's, more than `maxPoints` points.
std::string decodeDraco(const tinygltf::Model& m, const tinygltf::Primitive& p,
                        const std::vector<std::string>& semantics, unsigned long long maxPoints, DracoPrimitive* out);

// Decodes every bufferView with EXT_meshopt_compression (meshoptimizer: modes ATTRIBUTES, TRIANGLES,
// INDICES; filters OCTAHEDRAL, QUATERNION, EXPONENTIAL) into a buffer of its own appended to the model, and
// points the view at it. The extension's rules are checked before anything is decoded (source range inside
// its buffer, byteLength = byteStride x count, strides per mode and filter, sizes within `limits`, at most
// maxBufferBytes decoded in all); `fallbackBuffers` (prescanJson) hold no data: only compressed views may
// refer to them, and no extension may read from them. Before validateStructure.
std::string decompressMeshopt(tinygltf::Model& m, const std::vector<int>& fallbackBuffers, const GltfLimits& limits);

}  // namespace diffenv::gltf
