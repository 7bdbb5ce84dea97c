// gltf_validate.h — checks on untrusted glTF input: GLB container, JSON pre-scan, URI sandbox, accessor bounds.
#pragma once
#include <cstddef>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <tiny_gltf.h>

#include "renderer/io/gltf_loader.h"

// Every function returns "" on success or a one-line cause (without the file name).
namespace diffenv::gltf {

// ---- The raw file, before tinygltf sees it.

// Reads a regular file of 1..maxBytes bytes (size checked with fstat before reading). Records `path` in
// `opened` once it is open. No confinement: this is for the file the user named.
std::string readRegularFile(const std::string& path, long long maxBytes, std::vector<unsigned char>* out,
                            std::vector<std::string>* opened);

// Checks the GLB header and chunk layout and sets *json to the JSON chunk. tinygltf 2.7 checks the BIN
// chunk without its 8-byte header, so a crafted length makes it copy 8 bytes past the end of the file.
std::string checkGlbContainer(const std::vector<unsigned char>& file, std::string_view* json);

// What a material uses an image for (JsonFacts::imageRoles bits).
enum ImageRole : uint8_t { kRoughnessImage = 1, kNormalImage = 2, kBaseColorImage = 4 };

struct JsonFacts {
  std::vector<std::string> bufferUris;  // as written ("" when absent), or as rewritten
  std::vector<std::string> imageUris;   // as written ("" when absent, e.g. a bufferView image)
  std::vector<uint8_t> imageRoles;      // per image: ImageRole bits of the material slots whose source it is
  std::vector<int> fallbackBuffers;     // EXT_meshopt_compression fallback buffers (never read)
  std::string rewrittenJson;            // not empty: the JSON to parse instead (fallback buffers replaced)
};

// The ImageRole bits that `content` loads (roughness always).
uint8_t rolesLoaded(const SceneContent& content);

// Parses the JSON with a nesting and size limit (tinygltf 2.7 recurses once per level of nested "extras"
// and overflows the stack on a 200 KB file), checks declared buffer sizes against limits, and notes what
// each image is used for (roughness, normal map, base colour), mirroring how tinygltf reads indices, so that
// images nothing will shade with need never be read. EXT_meshopt_compression fallback buffers (which may
// have no data at all, and tinygltf 2.7 would then fail or copy the GLB's BIN chunk) are replaced by one
// byte in facts->rewrittenJson, and the indices of KHR_draco_mesh_compression primitives (whose accessors
// need no bufferView, which tinygltf 2.7 requires) move to kDracoIndices. `binary`: the JSON chunk of a .glb
// (buffer 0 without a URI is its BIN chunk).
std::string prescanJson(std::string_view json, bool binary, const GltfLimits& limits, JsonFacts* facts);

// Where prescanJson moves a KHR_draco_mesh_compression primitive's "indices" (into the extension object).
inline constexpr const char* kDracoIndices = "diffenv:indices";

// The .glb `file` (checked by checkGlbContainer) with its JSON chunk replaced by `json`.
std::vector<unsigned char> replaceGlbJson(const std::vector<unsigned char>& file, const std::string& json);

// tinygltf's own %XX / '+' decoding of external URIs, reproduced so that keys match what it opens.
std::string urlDecodeLikeTinygltf(const std::string& uri);

// ---- URI confinement: tinygltf::FsCallbacks that open only regular files inside one folder.

struct Sandbox {
  std::string folder;  // canonical model folder
  long long maxFileBytes = 0;
  std::set<std::string> skipped;                // sandboxKey()s of images nothing shades with: never opened
  std::vector<std::string>* opened = nullptr;   // canonical paths actually opened
  std::string lastProblem;                      // why the last external file was refused (one line)
  std::map<std::string, std::string> problems;  // the same, per URI (decoded, relative to the folder)
};

tinygltf::FsCallbacks sandboxCallbacks(Sandbox* box);
// The key under which `decodedUri` (relative to the folder) is stored in Sandbox::skipped.
std::string sandboxKey(const Sandbox& box, const std::string& decodedUri);

// ---- The parsed model: every buffer, bufferView and accessor (sparse parts included) lies in bounds.

std::string validateStructure(const tinygltf::Model& model, const GltfLimits& limits);

// ---- Bounds-checked reads; validateStructure() must have passed. Sparse substitution is applied.

int componentsOf(int type);  // TINYGLTF_TYPE_* -> 1..16, or 0
// Element i, component c -> out[i * components + c]; integers converted per `normalized` (unorm / snorm).
std::string readFloats(const tinygltf::Model& model, int accessor, std::vector<float>* out);
std::string readIndices(const tinygltf::Model& model, int accessor, std::vector<uint32_t>* out);
// The bytes of bufferView `view`.
std::string bufferViewBytes(const tinygltf::Model& model, int view, const unsigned char** data, size_t* size);

// A value from the file, made safe for a one-line message: control characters replaced, long text cut.
std::string quoteText(const std::string& text, size_t maxLength = 80);

}  // namespace diffenv::gltf
