// texture_decode.h — glTF materials to Scene materials: roughness factor and the decoded metallicRoughness G channel.
#pragma once
#include <cstddef>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <tiny_gltf.h>

#include "renderer/io/gltf_loader.h"

namespace diffenv::gltf {

// user_data for captureEncodedImage: which image indices to keep (the roughness sources).
struct ImageCapture {
  std::vector<bool> wanted;
};

// A tinygltf LoadImageDataFunction that decodes nothing. For a wanted URI image (file or data:) it keeps the
// encoded bytes in image->image (as_is = true, width = height = -1). A bufferView image is left empty: the
// pointer tinygltf 2.7 passes for it was computed without bounds checks, so the bytes are copied from the
// validated bufferView afterwards (gltf::bufferViewBytes).
bool captureEncodedImage(tinygltf::Image* image, int index, std::string* err, std::string* warn, int reqWidth,
                         int reqHeight, const unsigned char* bytes, int size, void* userData);

// Decodes an encoded PNG or JPEG from memory with OpenImageIO and keeps one channel as 8 bits: G, or the grey
// channel of a 1- or 2-channel image; 16-bit images are quantised. Width, height and channels are checked
// against `limits` from the header before any pixel is decoded. Returns "" or the cause.
std::string decodeRoughness(const unsigned char* data, size_t size, const GltfLimits& limits, int* width, int* height,
                            std::vector<unsigned char>* texels);

// Converts the glTF materials that primitives use, on first use, into Scene::materials and ::textures.
class MaterialConverter {
 public:
  // uriProblems: why external files were refused, by decoded URI (Sandbox::problems); notes: warnings.
  MaterialConverter(const tinygltf::Model& model, const std::map<std::string, std::string>& uriProblems,
                    const GltfLimits& limits, Scene& scene, std::vector<std::string>& notes);

  std::string check(int material) const;          // "" when -1 or an existing material
  std::string convert(int material, int* index);  // *index: into Scene::materials, -1 for the default

 private:
  std::string texture(int material, const tinygltf::TextureInfo& info, int* out);
  std::string decode(int image, RoughnessTexture* out);
  Wrap wrapOf(int mode, int sampler);

  const tinygltf::Model& m_;
  const std::map<std::string, std::string>& uriProblems_;
  const GltfLimits& limits_;
  Scene& scene_;
  std::vector<std::string>& notes_;
  std::vector<int> index_;                             // per glTF material: Scene index, -2 before conversion
  std::map<std::tuple<int, int, int>, int> textures_;  // (image, wrapS, wrapT) -> Scene::textures index
  std::map<int, int> firstTexture_;                    // image -> the first texture decoded from it
};

}  // namespace diffenv::gltf
