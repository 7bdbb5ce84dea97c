// texture_decode.h — glTF materials to Scene materials: factors, texture transforms and the decoded textures they use.
#pragma once
#include <cstddef>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include <tiny_gltf.h>

#include "renderer/io/gltf_loader.h"

namespace diffenv::gltf {

// user_data for captureEncodedImage: which image indices to keep (the sources of the slots loaded).
struct ImageCapture {
  std::vector<bool> wanted;
};

// A tinygltf LoadImageDataFunction that decodes nothing. For a wanted URI image (file or data:) it keeps the
// encoded bytes in image->image (as_is = true, width = height = -1). A bufferView image is left empty: the
// pointer tinygltf 2.7 passes for it was computed without bounds checks, so the bytes are copied from the
// validated bufferView afterwards (gltf::bufferViewBytes).
bool captureEncodedImage(tinygltf::Image* image, int index, std::string* err, std::string* warn, int reqWidth,
                         int reqHeight, const unsigned char* bytes, int size, void* userData);

// Decodes an encoded PNG or JPEG from memory with OpenImageIO into 8-bit texels, `channels` per texel:
// 1: G, or the grey channel of a 1- or 2-channel image (roughness); 4: RGBA, grey copied to RGB and a missing
// alpha 255 (normal maps, base colour). 16-bit images are quantised. Width, height and channels are checked
// against `limits` from the header before any pixel is decoded. Returns "" or the cause.
std::string decodeImage(const unsigned char* data, size_t size, const GltfLimits& limits, int channels, int* width,
                        int* height, std::vector<unsigned char>* texels);

// The texture slots of a material (which channel layout each decodes to).
enum class Slot { Roughness, Normal, BaseColor };

// What a glTF textureInfo / normalTextureInfo says.
struct SlotInfo {
  int index = -1;
  int texCoord = 0;
  const tinygltf::ExtensionMap* extensions = nullptr;
};

// Converts the glTF materials that primitives use, on first use, into Scene::materials and ::textures.
// Normal maps and base colour are converted only where `content` asks for them.
class MaterialConverter {
 public:
  // uriProblems: why external files were refused, by decoded URI (Sandbox::problems); notes: warnings.
  MaterialConverter(const tinygltf::Model& model, const std::map<std::string, std::string>& uriProblems,
                    const GltfLimits& limits, const SceneContent& content, Scene& scene,
                    std::vector<std::string>& notes);

  std::string check(int material) const;          // "" when -1 or an existing material
  std::string convert(int material, int* index);  // *index: into Scene::materials, -1 for the default

  // Whether primitives of `material` (checked) will be normal-mapped, so need tangents; *uv: the normal
  // texture's transform. Reads only the JSON: the image is decoded by convert().
  bool wantsNormalMap(int material, UvTransform* uv);

 private:
  std::string texture(int material, Slot slot, const SlotInfo& info, int* out, UvTransform* uv);
  // Whether the slot names a texture on TEXCOORD_0 (else a note, once); *uv: its KHR_texture_transform.
  bool slotUsable(int material, Slot slot, const SlotInfo& info, UvTransform* uv);
  std::string decode(int image, Slot slot, Texture* out);
  Wrap wrapOf(int mode, int sampler);
  void note(const std::string& text);  // once per distinct text

  const tinygltf::Model& m_;
  const std::map<std::string, std::string>& uriProblems_;
  const GltfLimits& limits_;
  const SceneContent content_;
  Scene& scene_;
  std::vector<std::string>& notes_;
  std::vector<int> index_;                                  // per glTF material: Scene index, -2 before conversion
  std::map<std::tuple<int, int, int, int>, int> textures_;  // (image, slot, wrapS, wrapT) -> Scene::textures index
  std::map<std::pair<int, int>, int> firstTexture_;         // (image, slot) -> the first texture decoded from it
};

}  // namespace diffenv::gltf
