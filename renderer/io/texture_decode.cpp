// texture_decode.cpp — glTF materials to Scene materials: factors, texture transforms, decoded PNG/JPEG textures.
#include "renderer/io/texture_decode.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "renderer/io/gltf_validate.h"

namespace diffenv::gltf {
namespace {

// The OIIO plugin for the bytes, chosen by signature so that no other reader (and no file) is tried.
const char* formatOf(const unsigned char* data, size_t size) {
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (size >= 8 && std::memcmp(data, png, 8) == 0) return "png";
  if (size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF) return "jpeg";
  return nullptr;
}

// Every PNG chunk (length, type, data, CRC) lies inside the bytes and an IEND ends them. libpng would
// otherwise read past the end, and OIIO 2.4 leaks when its read callback reports that.
std::string pngChunksProblem(const unsigned char* data, size_t size) {
  for (size_t at = 8;;) {
    if (size - at < 12) return "is a truncated PNG (no IEND chunk)";
    uint32_t length =
        uint32_t(data[at]) << 24 | uint32_t(data[at + 1]) << 16 | uint32_t(data[at + 2]) << 8 | data[at + 3];
    if (length > size - at - 12)
      return "is a truncated PNG (chunk at byte " + std::to_string(at) + " runs past the end)";
    if (std::memcmp(data + at + 4, "IEND", 4) == 0) return "";
    at += 12 + size_t(length);
  }
}

constexpr double kMaxTransform = 1e6;  // |offset|, |scale|, |rotation| and |normal scale| beyond this: ignored

// KHR_texture_transform (an object of offset [2], rotation, scale [2], texCoord): "" and *uv (T x R x S of
// the extension) and *texCoord, or why it is unusable.
std::string parseTransform(const tinygltf::Value& ext, UvTransform* uv, int* texCoord) {
  if (!ext.IsObject()) return "is not an object";
  double offset[2] = {0.0, 0.0}, scale[2] = {1.0, 1.0}, rotation = 0.0;
  for (auto [key, out] : {std::pair{"offset", offset}, std::pair{"scale", scale}}) {
    if (!ext.Has(key)) continue;
    const tinygltf::Value& v = ext.Get(key);
    if (!v.IsArray() || v.ArrayLen() != 2 || !v.Get(0).IsNumber() || !v.Get(1).IsNumber())
      return std::string(key) + " is not two numbers";
    for (int k = 0; k < 2; ++k) out[k] = v.Get(k).GetNumberAsDouble();
  }
  if (ext.Has("rotation")) {
    if (!ext.Get("rotation").IsNumber()) return "rotation is not a number";
    rotation = ext.Get("rotation").GetNumberAsDouble();
  }
  if (ext.Has("texCoord")) {
    const tinygltf::Value& t = ext.Get("texCoord");
    double v = t.IsNumber() ? t.GetNumberAsDouble() : -1.0;
    if (!(v >= 0.0 && v <= 64.0 && v == std::floor(v))) return "texCoord is not a set index";
    *texCoord = int(v);
  }
  for (double v : {offset[0], offset[1], scale[0], scale[1], rotation})
    if (!(std::abs(v) <= kMaxTransform)) return "has a value that is not finite or beyond 1e6";
  const double c = std::cos(rotation), s = std::sin(rotation);
  // translation x rotation x scale, the rotation matrix as the extension writes it: (c, s; -s, c).
  uv->row0 = glm::vec3(float(c * scale[0]), float(s * scale[1]), float(offset[0]));
  uv->row1 = glm::vec3(float(-s * scale[0]), float(c * scale[1]), float(offset[1]));
  return "";
}

std::string oneLine(std::string s) {
  for (char& c : s)
    if ((unsigned char)c < 0x20) c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s.size() > 160 ? s.substr(0, 160) + "..." : s;
}

}  // namespace

bool captureEncodedImage(tinygltf::Image* image, int index, std::string*, std::string*, int, int,
                         const unsigned char* bytes, int size, void* userData) {
  const ImageCapture& capture = *static_cast<const ImageCapture*>(userData);
  image->as_is = true;
  image->width = image->height = image->component = -1;
  image->image.clear();
  if (image->bufferView >= 0) return true;  // never touch tinygltf's unchecked pointer
  bool wanted = index >= 0 && size_t(index) < capture.wanted.size() && capture.wanted[size_t(index)];
  if (wanted && bytes && size > 0) image->image.assign(bytes, bytes + size);
  return true;
}

std::string decodeImage(const unsigned char* data, size_t size, const GltfLimits& limits, int channels, int* width,
                        int* height, std::vector<unsigned char>* texels, bool invertAlpha) {
  const char* format = formatOf(data, size);
  if (!format) return "is not a PNG or JPEG image";
  if (std::strcmp(format, "png") == 0) {
    std::string problem = pngChunksProblem(data, size);
    if (!problem.empty()) return problem;
  }
  OIIO::Filesystem::IOMemReader memory(data, size);
  auto in = OIIO::ImageInput::create(format);
  if (!in || !in->supports("ioproxy") || !in->set_ioproxy(&memory)) {
    OIIO::geterror();
    return std::string("cannot create the OpenImageIO ") + format + " reader";
  }
  OIIO::ImageSpec spec;
  if (!in->open(std::string("memory.") + format, spec)) return "cannot be decoded (" + oneLine(in->geterror()) + ")";
  long long pixels = (long long)spec.width * spec.height;
  if (spec.width <= 0 || spec.height <= 0 || spec.depth != 1 || spec.nchannels < 1 || spec.nchannels > 4)
    return "has an unusable header (" + std::to_string(spec.width) + " x " + std::to_string(spec.height) + ", " +
           std::to_string(spec.nchannels) + " channels)";
  if (spec.width > limits.maxImageDimension || spec.height > limits.maxImageDimension || pixels > limits.maxImagePixels)
    return "is " + std::to_string(spec.width) + " x " + std::to_string(spec.height) + " pixels (limit " +
           std::to_string(limits.maxImageDimension) + " per side, " + std::to_string(limits.maxImagePixels) +
           " in all)";
  if (channels == 1 && !invertAlpha) {
    int channel = spec.nchannels >= 3 ? 1 : 0;  // G, or grey
    texels->assign(size_t(pixels), 0);
    if (!in->read_image(0, 0, channel, channel + 1, OIIO::TypeDesc::UINT8, texels->data()))
      return "cannot be decoded (" + oneLine(in->geterror()) + ")";
  } else {
    const int nc = spec.nchannels;
    std::vector<unsigned char> raw(size_t(pixels) * size_t(nc));
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, raw.data()))
      return "cannot be decoded (" + oneLine(in->geterror()) + ")";
    texels->assign(size_t(pixels) * 4, 255);
    for (size_t i = 0; i < size_t(pixels); ++i) {
      const unsigned char* p = &raw[i * size_t(nc)];
      unsigned char* q = &(*texels)[4 * i];
      if (nc >= 3) {
        q[0] = p[0], q[1] = p[1], q[2] = p[2];
        if (nc == 4) q[3] = p[3];
      } else {
        q[0] = q[1] = q[2] = p[0];  // grey (and alpha)
        if (nc == 2) q[3] = p[1];
      }
    }
  }
  in->close();
  if (channels == 1 && invertAlpha) {  // glossiness (A) as roughness: 255 - A, in place
    for (size_t i = 0; i < size_t(pixels); ++i) (*texels)[i] = uint8_t(255 - (*texels)[4 * i + 3]);
    texels->resize(size_t(pixels));
  }
  *width = spec.width;
  *height = spec.height;
  return "";
}

namespace {

constexpr const char* kSpecGloss = "KHR_materials_pbrSpecularGlossiness";

const tinygltf::Value* member(const tinygltf::Value& object, const char* key) {
  return object.IsObject() && object.Has(key) ? &object.Get(key) : nullptr;
}

const tinygltf::Value* transformOf(const tinygltf::ExtensionMap& extensions) {
  auto it = extensions.find("KHR_texture_transform");
  return it != extensions.end() ? &it->second : nullptr;
}

SlotInfo infoOf(const tinygltf::TextureInfo& t, const char* name) {
  return {t.index, t.texCoord, transformOf(t.extensions), name};
}
SlotInfo infoOf(const tinygltf::NormalTextureInfo& t, const char* name) {
  return {t.index, t.texCoord, transformOf(t.extensions), name};
}

// A textureInfo inside an extension, which tinygltf leaves as JSON: {index, texCoord, extensions}.
SlotInfo infoOf(const tinygltf::Value* t, const char* name) {
  SlotInfo info;
  info.name = name;
  if (!t) return info;
  const tinygltf::Value* index = member(*t, "index");
  const tinygltf::Value* texCoord = member(*t, "texCoord");
  auto whole = [](const tinygltf::Value* v, double* out) {
    *out = v && v->IsNumber() ? v->GetNumberAsDouble() : -1.0;
    return *out >= 0.0 && *out < 2147483647.0 && *out == std::floor(*out);
  };
  double i = -1.0, c = 0.0;
  info.malformed = !t->IsObject() || !whole(index, &i) || (texCoord && !whole(texCoord, &c));
  if (info.malformed) return info;
  info.index = int(i);
  info.texCoord = int(std::min(c, 1e6));
  if (const tinygltf::Value* ext = member(*t, "extensions")) info.transform = member(*ext, "KHR_texture_transform");
  return info;
}

}  // namespace

const tinygltf::Value* specularGlossiness(const tinygltf::Material& material) {
  auto it = material.extensions.find(kSpecGloss);
  // tinygltf keeps an empty object ({}: every default) as a null value.
  if (it == material.extensions.end() || !(it->second.IsObject() || it->second.Type() == tinygltf::NULL_TYPE))
    return nullptr;
  return &it->second;
}

MaterialConverter::MaterialConverter(const tinygltf::Model& model,
                                     const std::map<std::string, std::string>& uriProblems, const GltfLimits& limits,
                                     const SceneContent& content, Scene& scene, std::vector<std::string>& notes)
    : m_(model),
      uriProblems_(uriProblems),
      limits_(limits),
      content_(content),
      scene_(scene),
      notes_(notes),
      index_(model.materials.size(), -2) {}

void MaterialConverter::note(const std::string& text) {
  if (std::find(notes_.begin(), notes_.end(), text) == notes_.end()) notes_.push_back(text);
}

std::string MaterialConverter::check(int material) const {
  if (material >= -1 && material < int(m_.materials.size())) return "";
  return "material " + std::to_string(material) + " does not exist (there are " + std::to_string(m_.materials.size()) +
         ")";
}

SlotInfo MaterialConverter::slotInfo(int material, Slot slot) const {
  const tinygltf::Material& src = m_.materials[size_t(material)];
  if (slot == Slot::Normal) return infoOf(src.normalTexture, "normalTexture");
  if (const tinygltf::Value* sg = specularGlossiness(src)) {
    if (slot == Slot::BaseColor) return infoOf(member(*sg, "diffuseTexture"), "diffuseTexture");
    return infoOf(member(*sg, "specularGlossinessTexture"), "specularGlossinessTexture");
  }
  if (slot == Slot::BaseColor) return infoOf(src.pbrMetallicRoughness.baseColorTexture, "baseColorTexture");
  return infoOf(src.pbrMetallicRoughness.metallicRoughnessTexture, "metallicRoughnessTexture");
}

float MaterialConverter::unitFactor(double v, const std::string& what) {
  if (!(v >= 0.0 && v <= 1.0)) {
    note(what + " is outside [0, 1], clamped");
    v = std::isnan(v) ? 1.0 : std::clamp(v, 0.0, 1.0);
  }
  return float(v);
}

// t = roughnessFactor x G (metal-rough), or 1 - glossinessFactor x A (spec-gloss; Material in scene.h).
std::string MaterialConverter::roughness(int material, Material* mat) {
  const tinygltf::Material& src = m_.materials[size_t(material)];
  const std::string who = "material " + std::to_string(material);
  const tinygltf::Value* sg = specularGlossiness(src);
  SlotUse use;
  std::string problem;
  if (!sg) {
    mat->roughnessFactor = unitFactor(src.pbrMetallicRoughness.roughnessFactor, who + " roughnessFactor");
    problem = texture(material, Slot::Roughness, slotInfo(material, Slot::Roughness), &use);
  } else {
    const tinygltf::Value* g = member(*sg, "glossinessFactor");
    double glossiness = 1.0;
    if (g && g->IsNumber()) glossiness = g->GetNumberAsDouble();
    else if (g) note(who + " " + kSpecGloss + ".glossinessFactor is not a number, using 1");
    const float factor = unitFactor(glossiness, who + " glossinessFactor");
    problem = texture(material, Slot::Glossiness, slotInfo(material, Slot::Glossiness), &use);
    const bool textured = use.texture >= 0;
    mat->roughnessFactor = textured ? factor : 1.0f - factor;
    mat->roughnessOffset = textured ? 1.0f - factor : 0.0f;
  }
  mat->roughnessTexture = use.texture;
  mat->roughnessUv = use.uv;
  mat->roughnessSet = use.set;
  return problem;
}

// baseColorFactor x baseColorTexture, or (spec-gloss) diffuseFactor x diffuseTexture.
std::string MaterialConverter::baseColor(int material, Material* mat) {
  const tinygltf::Material& src = m_.materials[size_t(material)];
  const tinygltf::Value* sg = specularGlossiness(src);
  const std::string who = "material " + std::to_string(material) + " " + (sg ? "diffuseFactor" : "baseColorFactor");
  std::vector<double> f = src.pbrMetallicRoughness.baseColorFactor;
  bool numbers = f.size() == 4;
  if (sg) {
    const tinygltf::Value* d = member(*sg, "diffuseFactor");
    f.assign(4, 1.0);
    numbers = !d || (d->IsArray() && d->ArrayLen() == 4);
    for (int k = 0; d && numbers && k < 4; ++k) {
      numbers = d->Get(k).IsNumber();
      if (numbers) f[size_t(k)] = d->Get(k).GetNumberAsDouble();
    }
  }
  if (!numbers) note(who + " is not 4 numbers, using 1, 1, 1, 1");
  for (int k = 0; k < 4 && numbers; ++k) mat->baseColorFactor[k] = unitFactor(f[size_t(k)], who);
  SlotUse use;
  std::string problem = texture(material, Slot::BaseColor, slotInfo(material, Slot::BaseColor), &use);
  mat->baseColorTexture = use.texture;
  mat->baseColorUv = use.uv;
  mat->baseColorSet = use.set;
  return problem;
}

std::string MaterialConverter::convert(int material, int* out) {
  *out = -1;
  if (material < 0) return "";
  if (index_[size_t(material)] != -2) {
    *out = index_[size_t(material)];
    return "";
  }
  const tinygltf::Material& src = m_.materials[size_t(material)];
  const std::string who = "material " + std::to_string(material);
  Material mat;
  mat.doubleSided = src.doubleSided;
  std::string problem = roughness(material, &mat);
  if (problem.empty() && content_.normalMaps) {
    SlotUse use;
    problem = texture(material, Slot::Normal, slotInfo(material, Slot::Normal), &use);
    mat.normalTexture = use.texture;
    mat.normalUv = use.uv;
    mat.normalSet = use.set;
    double scale = src.normalTexture.scale;
    if (mat.normalTexture >= 0 && !(std::abs(scale) <= kMaxTransform)) {
      note(who + " normalTexture.scale is not finite or beyond 1e6, using 1");
      scale = 1.0;
    }
    mat.normalScale = float(scale);
  }
  if (problem.empty() && content_.baseColor) problem = baseColor(material, &mat);
  if (!problem.empty()) return problem;
  index_[size_t(material)] = *out = int(scene_.materials.size());
  scene_.materials.push_back(mat);
  return "";
}

bool MaterialConverter::wantsNormalMap(int material, SlotUse* use) {
  if (!content_.normalMaps || material < 0 || size_t(material) >= m_.materials.size()) return false;
  const SlotInfo info = slotInfo(material, Slot::Normal);
  if (info.index < 0 || size_t(info.index) >= m_.textures.size()) return false;
  const int source = m_.textures[size_t(info.index)].source;
  return source >= 0 && size_t(source) < m_.images.size() && slotUsable(material, info, use);
}

bool MaterialConverter::readsUv1(int material) {
  if (material < 0 || size_t(material) >= m_.materials.size()) return false;
  for (Slot slot : {Slot::Roughness, Slot::Normal, Slot::BaseColor}) {
    if ((slot == Slot::Normal && !content_.normalMaps) || (slot == Slot::BaseColor && !content_.baseColor)) continue;
    const SlotInfo info = slotInfo(material, slot);
    SlotUse use;
    if (info.index >= 0 && size_t(info.index) < m_.textures.size() && slotUsable(material, info, &use) && use.set == 1)
      return true;
  }
  return false;
}

Wrap MaterialConverter::wrapOf(int mode, int sampler) {
  switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_REPEAT: return Wrap::Repeat;
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Wrap::ClampToEdge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Wrap::MirroredRepeat;
    default:
      note("sampler " + std::to_string(sampler) + " has wrap mode " + std::to_string(mode) + ", using REPEAT");
      return Wrap::Repeat;
  }
}

bool MaterialConverter::slotUsable(int material, const SlotInfo& info, SlotUse* use) {
  const std::string who = "material " + std::to_string(material) + " " + info.name;
  int texCoord = info.texCoord;
  use->uv = UvTransform{};
  if (info.transform) {
    UvTransform parsed;
    std::string bad = parseTransform(*info.transform, &parsed, &texCoord);
    if (bad.empty()) use->uv = parsed;
    else note(who + " KHR_texture_transform " + bad + ", ignored");
  }
  if (texCoord > 1) {
    note(who + " uses TEXCOORD_" + std::to_string(texCoord) + ", ignored (only TEXCOORD_0 and TEXCOORD_1)");
    return false;
  }
  use->set = texCoord;
  return true;
}

std::string MaterialConverter::texture(int material, Slot slot, const SlotInfo& info, SlotUse* use) {
  std::string who = "material " + std::to_string(material) + " " + info.name;
  auto count = [](size_t n) { return " (there are " + std::to_string(n) + ")"; };
  *use = SlotUse{};
  if (info.malformed) return who + " is not a textureInfo with an index";
  if (info.index == -1) return "";
  if (info.index < 0 || size_t(info.index) >= m_.textures.size())
    return who + " refers to texture " + std::to_string(info.index) + count(m_.textures.size());
  if (!slotUsable(material, info, use)) return "";
  const tinygltf::Texture& tex = m_.textures[size_t(info.index)];
  std::string texName = "texture " + std::to_string(info.index);
  if (tex.source == -1) {
    note(texName + " has no PNG/JPEG source, ignored");
    return "";
  }
  if (tex.source < 0 || size_t(tex.source) >= m_.images.size())
    return texName + " refers to image " + std::to_string(tex.source) + count(m_.images.size());
  if (tex.sampler < -1 || tex.sampler >= int(m_.samplers.size()))
    return texName + " refers to sampler " + std::to_string(tex.sampler) + count(m_.samplers.size());
  Wrap s = Wrap::Repeat, t = Wrap::Repeat;
  if (tex.sampler >= 0) {
    s = wrapOf(m_.samplers[size_t(tex.sampler)].wrapS, tex.sampler);
    t = wrapOf(m_.samplers[size_t(tex.sampler)].wrapT, tex.sampler);
  }
  auto key = std::make_tuple(tex.source, int(slot), int(s), int(t));
  if (auto it = textures_.find(key); it != textures_.end()) {
    use->texture = it->second;
    return "";
  }
  Texture rt;
  if (auto first = firstTexture_.find({tex.source, int(slot)}); first != firstTexture_.end()) {
    rt = scene_.textures[size_t(first->second)];  // same image, another sampler: reuse the texels
  } else {
    std::string problem = decode(tex.source, slot, &rt);
    if (!problem.empty()) return problem;
    firstTexture_[{tex.source, int(slot)}] = int(scene_.textures.size());
  }
  rt.wrapS = s;
  rt.wrapT = t;
  use->texture = textures_[key] = int(scene_.textures.size());
  scene_.textures.push_back(std::move(rt));
  return "";
}

std::string MaterialConverter::decode(int image, Slot slot, Texture* out) {
  const tinygltf::Image& img = m_.images[size_t(image)];
  bool external = !img.uri.empty() && img.uri.rfind("data:", 0) != 0;
  out->name = !img.name.empty() ? img.name : external ? img.uri : "image " + std::to_string(image);
  out->channels = slot == Slot::Roughness || slot == Slot::Glossiness ? 1 : 4;
  out->srgb = slot == Slot::BaseColor;
  std::string who = "image " + std::to_string(image);
  if (external) who.append(" ").append(quoteText(img.uri));
  const unsigned char* data = img.image.data();
  size_t size = img.image.size();
  if (img.bufferView >= 0) {
    std::string problem = bufferViewBytes(m_, img.bufferView, &data, &size);
    if (!problem.empty()) return who + ": " + problem;
  } else if (size == 0) {
    auto it = uriProblems_.find(urlDecodeLikeTinygltf(img.uri));
    return who + " is not loaded: " + (it != uriProblems_.end() ? it->second : std::string("it could not be read"));
  }
  if (size == 0) return who + " is empty";
  std::string problem = decodeImage(data, size, limits_, out->channels, &out->width, &out->height, &out->texels,
                                    slot == Slot::Glossiness);
  return problem.empty() ? "" : who + " " + problem;
}

}  // namespace diffenv::gltf
