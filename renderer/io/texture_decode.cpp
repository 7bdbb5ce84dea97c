// texture_decode.cpp — glTF materials to Scene materials: roughness factor and the decoded metallicRoughness G channel.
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

std::string decodeRoughness(const unsigned char* data, size_t size, const GltfLimits& limits, int* width, int* height,
                            std::vector<unsigned char>* texels) {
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
  int channel = spec.nchannels >= 3 ? 1 : 0;  // G, or grey
  texels->assign(size_t(pixels), 0);
  if (!in->read_image(0, 0, channel, channel + 1, OIIO::TypeDesc::UINT8, texels->data()))
    return "cannot be decoded (" + oneLine(in->geterror()) + ")";
  in->close();
  *width = spec.width;
  *height = spec.height;
  return "";
}

MaterialConverter::MaterialConverter(const tinygltf::Model& model,
                                     const std::map<std::string, std::string>& uriProblems, const GltfLimits& limits,
                                     Scene& scene, std::vector<std::string>& notes)
    : m_(model),
      uriProblems_(uriProblems),
      limits_(limits),
      scene_(scene),
      notes_(notes),
      index_(model.materials.size(), -2) {}

std::string MaterialConverter::check(int material) const {
  if (material >= -1 && material < int(m_.materials.size())) return "";
  return "material " + std::to_string(material) + " does not exist (there are " + std::to_string(m_.materials.size()) +
         ")";
}

std::string MaterialConverter::convert(int material, int* out) {
  *out = -1;
  if (material < 0) return "";
  if (index_[size_t(material)] != -2) {
    *out = index_[size_t(material)];
    return "";
  }
  const tinygltf::Material& src = m_.materials[size_t(material)];
  Material mat;
  double r = src.pbrMetallicRoughness.roughnessFactor;
  if (!(r >= 0.0 && r <= 1.0)) {
    notes_.push_back("material " + std::to_string(material) + " roughnessFactor is outside [0, 1], clamped");
    r = std::isnan(r) ? 1.0 : std::clamp(r, 0.0, 1.0);
  }
  mat.roughnessFactor = float(r);
  mat.doubleSided = src.doubleSided;
  std::string problem = texture(material, src.pbrMetallicRoughness.metallicRoughnessTexture, &mat.roughnessTexture);
  if (!problem.empty()) return problem;
  index_[size_t(material)] = *out = int(scene_.materials.size());
  scene_.materials.push_back(mat);
  return "";
}

Wrap MaterialConverter::wrapOf(int mode, int sampler) {
  switch (mode) {
    case TINYGLTF_TEXTURE_WRAP_REPEAT: return Wrap::Repeat;
    case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE: return Wrap::ClampToEdge;
    case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT: return Wrap::MirroredRepeat;
    default:
      notes_.push_back("sampler " + std::to_string(sampler) + " has wrap mode " + std::to_string(mode) +
                       ", using REPEAT");
      return Wrap::Repeat;
  }
}

std::string MaterialConverter::texture(int material, const tinygltf::TextureInfo& info, int* out) {
  std::string who = "material " + std::to_string(material) + " metallicRoughnessTexture";
  auto count = [](size_t n) { return " (there are " + std::to_string(n) + ")"; };
  if (info.index == -1) return "";
  if (info.index < 0 || size_t(info.index) >= m_.textures.size())
    return who + " refers to texture " + std::to_string(info.index) + count(m_.textures.size());
  if (info.texCoord != 0) {
    notes_.push_back(who + " uses TEXCOORD_" + std::to_string(info.texCoord) + ", ignored (only TEXCOORD_0)");
    return "";
  }
  const tinygltf::Texture& tex = m_.textures[size_t(info.index)];
  std::string texName = "texture " + std::to_string(info.index);
  if (tex.source == -1) {
    notes_.push_back(texName + " has no PNG/JPEG source, ignored");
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
  auto key = std::make_tuple(tex.source, int(s), int(t));
  if (auto it = textures_.find(key); it != textures_.end()) {
    *out = it->second;
    return "";
  }
  RoughnessTexture rt;
  if (auto first = firstTexture_.find(tex.source); first != firstTexture_.end()) {
    rt = scene_.textures[size_t(first->second)];  // same image, another sampler: reuse the texels
  } else {
    std::string problem = decode(tex.source, &rt);
    if (!problem.empty()) return problem;
    firstTexture_[tex.source] = int(scene_.textures.size());
  }
  rt.wrapS = s;
  rt.wrapT = t;
  *out = textures_[key] = int(scene_.textures.size());
  scene_.textures.push_back(std::move(rt));
  return "";
}

std::string MaterialConverter::decode(int image, RoughnessTexture* out) {
  const tinygltf::Image& img = m_.images[size_t(image)];
  bool external = !img.uri.empty() && img.uri.rfind("data:", 0) != 0;
  out->name = !img.name.empty() ? img.name : external ? img.uri : "image " + std::to_string(image);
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
  std::string problem = decodeRoughness(data, size, limits_, &out->width, &out->height, &out->texels);
  return problem.empty() ? "" : who + " " + problem;
}

}  // namespace diffenv::gltf
