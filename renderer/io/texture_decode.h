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
// 1: G, or the grey channel of a 1- or 2-channel image (roughness), or with `invertAlpha` 255 - A (a
// spec-gloss glossiness texture as roughness; 255 without alpha); 4: RGBA, grey copied to RGB and a missing
// alpha 255 (normal maps, base colour). 16-bit images are quantised. Width, height and channels are checked
// against `limits` from the header before any pixel is decoded. Returns "" or the cause.
std::string decodeImage(const unsigned char* data, size_t size, const GltfLimits& limits, int channels, int* width,
                        int* height, std::vector<unsigned char>* texels, bool invertAlpha = false);

// The texture slots of a material (which channel layout each decodes to). Glossiness: the roughness slot of
// a KHR_materials_pbrSpecularGlossiness material (its specularGlossinessTexture, 255 - A).
enum class Slot { Roughness, Normal, BaseColor, Glossiness };

// What a glTF textureInfo / normalTextureInfo says.
struct SlotInfo {
  int index = -1;
  int texCoord = 0;
  const tinygltf::Value* transform = nullptr;  // its KHR_texture_transform, if any
  const char* name = "";                       // for messages: "metallicRoughnessTexture", ...
  bool malformed = false;                      // an extension's textureInfo that is not {index, texCoord}
};

// Where a converted slot reads: the Scene texture (or -1), its transform and UV set (0 or 1).
struct SlotUse {
  int texture = -1;
  UvTransform uv;
  int set = 0;
};

// Converts the glTF materials that primitives use, on first use, into Scene::materials and ::textures.
// Normal maps and base colour are converted only where `content` asks for them. A material with
// KHR_materials_pbrSpecularGlossiness takes its roughness (1 - glossiness) and base colour (diffuse) from
// the extension, not from pbrMetallicRoughness.
class MaterialConverter {
 public:
  // uriProblems: why external files were refused, by decoded URI (Sandbox::problems); notes: warnings.
  MaterialConverter(const tinygltf::Model& model, const std::map<std::string, std::string>& uriProblems,
                    const GltfLimits& limits, const SceneContent& content, Scene& scene,
                    std::vector<std::string>& notes);

  std::string check(int material) const;          // "" when -1 or an existing material
  std::string convert(int material, int* index);  // *index: into Scene::materials, -1 for the default

  // Whether primitives of `material` (checked) will be normal-mapped, so need tangents; *use: the normal
  // texture's transform and UV set. Reads only the JSON: the image is decoded by convert().
  bool wantsNormalMap(int material, SlotUse* use);
  // Whether a slot that `content` loads names TEXCOORD_1 (its primitives then read that set). JSON only.
  bool readsUv1(int material);

 private:
  std::string texture(int material, Slot slot, const SlotInfo& info, SlotUse* use);
  // Whether the slot names a texture on TEXCOORD_0 or _1 (else a note, once); fills use->uv (its
  // KHR_texture_transform) and use->set.
  bool slotUsable(int material, const SlotInfo& info, SlotUse* use);
  SlotInfo slotInfo(int material, Slot slot) const;  // the textureInfo a slot reads (spec-gloss aware)
  std::string decode(int image, Slot slot, Texture* out);
  Wrap wrapOf(int mode, int sampler);
  void note(const std::string& text);  // once per distinct text
  std::string roughness(int material, Material* mat);
  std::string baseColor(int material, Material* mat);
  // A factor in [0, 1] (clamped, NaN -> 1, with a note) from a number.
  float unitFactor(double value, const std::string& what);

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

// The KHR_materials_pbrSpecularGlossiness object of a material (possibly a null value: all defaults), or null
// when it has none (or something that is not an object).
const tinygltf::Value* specularGlossiness(const tinygltf::Material& material);

}  // namespace diffenv::gltf
