// gltf_validate.cpp — checks on untrusted glTF input: GLB container, JSON pre-scan, URI sandbox, accessor bounds.
#include "renderer/io/gltf_validate.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <limits>

#include <nlohmann/json.hpp>

namespace diffenv::gltf {
namespace {

namespace fs = std::filesystem;
using u64 = unsigned long long;

constexpr int kMaxJsonDepth = 64;            // glTF itself needs 6; the rest is "extras"
constexpr u64 kMaxJsonTokens = 16ull << 20;  // bounds the DOMs built by us and by tinygltf

std::string str(u64 v) { return std::to_string(v); }

// ---------------------------------------------------------------- files

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// Reads an open file whose fstat says regular and at most maxBytes.
std::string readOpenFile(int fd, long long maxBytes, std::vector<unsigned char>* out) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) return std::string("cannot stat: ") + std::strerror(errno);
  if (S_ISDIR(st.st_mode)) return "is a directory";
  if (!S_ISREG(st.st_mode)) return "is not a regular file";
  if (st.st_size <= 0) return "is empty";
  if (st.st_size > maxBytes) return "is " + str(u64(st.st_size)) + " bytes (limit " + str(u64(maxBytes)) + ")";
  out->assign(size_t(st.st_size), 0);
  size_t done = 0;
  while (done < out->size()) {
    ssize_t n = ::read(fd, out->data() + done, out->size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return std::string("read error: ") + std::strerror(errno);
    if (n == 0) return "was truncated while reading";
    done += size_t(n);
  }
  return "";
}

std::string openError(int err) {
  if (err == ENOENT) return "does not exist";
  if (err == ELOOP) return "is a symbolic link that changed while opening";
  return std::string("cannot be opened: ") + std::strerror(err);
}

bool isInside(const std::string& path, const std::string& folder) {
  std::string prefix = folder.back() == '/' ? folder : folder + "/";
  return path.size() > prefix.size() && path.compare(0, prefix.size(), prefix) == 0;
}

// ---------------------------------------------------------------- sandbox

// tinygltf joins (folder, uri) and (".", uri); both are mapped back to the URI relative to the folder,
// so the current directory never matters.
bool relativePart(const Sandbox& box, const std::string& path, std::string* rel) {
  std::string prefix = box.folder.back() == '/' ? box.folder : box.folder + "/";
  for (const std::string& p : {prefix, std::string("./")}) {
    if (path.size() >= p.size() && path.compare(0, p.size(), p) == 0) {
      *rel = path.substr(p.size());
      return true;
    }
  }
  return false;
}

// The lexical rules: a relative path of plain components, no scheme, no "..".
std::string lexicalProblem(const std::string& rel) {
  if (rel.empty()) return "an empty URI";
  if (rel.find('\0') != std::string::npos) return "a NUL byte";
  if (rel.rfind("data:", 0) == 0) return "an unsupported data: URI (base64 PNG, JPEG or octet-stream only)";
  size_t colon = rel.find(':');
  if (colon != std::string::npos && colon > 0 && std::isalpha((unsigned char)rel[0]) &&
      rel.find_first_of("/\\?#") > colon) {
    bool scheme = true;
    for (size_t i = 1; i < colon; ++i)
      scheme = scheme && (std::isalnum((unsigned char)rel[i]) || rel[i] == '+' || rel[i] == '-' || rel[i] == '.');
    if (scheme) return "a " + quoteText(rel.substr(0, colon + 1), 16) + " scheme (only relative paths and data: URIs)";
  }
  if (rel[0] == '/' || rel[0] == '\\') return "an absolute path";
  for (size_t start = 0; start <= rel.size();) {
    size_t end = std::min(rel.find_first_of("/\\", start), rel.size());
    if (rel.compare(start, end - start, "..") == 0) return "a '..' component";
    start = end + 1;
  }
  return "";
}

// Resolves rel (symlinks followed) and checks it names a regular file inside the folder, small enough.
std::string resolveInside(const Sandbox& box, const std::string& rel, std::string* resolved) {
  std::error_code ec;
  fs::path canon = fs::weakly_canonical(fs::path(box.folder) / rel, ec);
  if (ec) return "cannot be resolved: " + ec.message();
  *resolved = canon.string();
  if (*resolved == box.folder) return "is a directory (the model folder)";
  if (!isInside(*resolved, box.folder)) return "resolves outside the model folder";
  struct stat st {};
  if (::stat(resolved->c_str(), &st) != 0) return openError(errno);
  if (S_ISDIR(st.st_mode)) return "is a directory";
  if (!S_ISREG(st.st_mode)) return "is not a regular file";
  if (st.st_size > box.maxFileBytes)
    return "is " + str(u64(st.st_size)) + " bytes (limit " + str(u64(box.maxFileBytes)) + ")";
  return "";
}

enum class Check { Ok, Skipped, Refused };

Check checkPath(Sandbox& box, const std::string& path, std::string* resolved) {
  std::string rel, problem;
  if (!relativePart(box, path, &rel)) {
    box.lastProblem = "external file " + quoteText(path) + " is outside the model folder";
    return Check::Refused;
  }
  if (box.skipped.count(sandboxKey(box, rel))) return Check::Skipped;
  problem = lexicalProblem(rel);
  if (!problem.empty()) {
    box.lastProblem = "URI " + quoteText(rel) + " refused: it has " + problem;
  } else if (!(problem = resolveInside(box, rel, resolved)).empty()) {
    box.lastProblem = "external file " + quoteText(rel) + " " + problem;
  } else {
    return Check::Ok;
  }
  box.problems.emplace(rel, box.lastProblem);
  return Check::Refused;
}

bool sandboxExists(const std::string& path, void* user) {
  std::string resolved;
  return checkPath(*static_cast<Sandbox*>(user), path, &resolved) == Check::Ok;
}

std::string sandboxExpand(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion

bool sandboxRead(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  Sandbox& box = *static_cast<Sandbox*>(user);
  std::string resolved;
  Check check = checkPath(box, path, &resolved);
  if (check != Check::Ok) {
    if (err) *err += check == Check::Skipped ? std::string("not needed\n") : box.lastProblem + "\n";
    return false;
  }
  Fd f;
  f.fd = ::open(resolved.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (f.fd < 0) {
    box.lastProblem = "external file " + quoteText(resolved) + " " + openError(errno);
    if (err) *err += box.lastProblem + "\n";
    return false;
  }
  // The path was checked before opening; check what was opened too (a symlink swapped in between).
  char link[4096];
  ssize_t n = ::readlink(("/proc/self/fd/" + std::to_string(f.fd)).c_str(), link, sizeof link - 1);
  std::string actual = n > 0 ? std::string(link, size_t(n)) : resolved;
  if (box.opened) box.opened->push_back(actual);
  if (!isInside(actual, box.folder)) {
    box.lastProblem = "external file " + quoteText(resolved) + " resolves outside the model folder";
    if (err) *err += box.lastProblem + "\n";
    return false;
  }
  std::string problem = readOpenFile(f.fd, box.maxFileBytes, out);
  if (!problem.empty()) {
    box.lastProblem = "external file " + quoteText(resolved) + " " + problem;
    if (err) *err += box.lastProblem + "\n";
    out->clear();
    return false;
  }
  return true;
}

bool sandboxWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is disabled\n";
  return false;
}

// ---------------------------------------------------------------- JSON pre-scan

using json = nlohmann::json;

struct JsonLimitHit {
  std::string what;
};

// tinygltf's GetInt: an integer-typed JSON number, truncated to int.
bool jsonInt(const json& o, const char* key, int* v) {
  auto it = o.find(key);
  if (it == o.end() || !(it->is_number_integer() || it->is_number_unsigned())) return false;
  *v = static_cast<int>(it->get<int64_t>());
  return true;
}

std::string jsonString(const json& o, const char* key) {
  auto it = o.find(key);
  return it != o.end() && it->is_string() ? it->get<std::string>() : std::string();
}

const json* jsonArray(const json& o, const char* key) {
  auto it = o.find(key);
  return it != o.end() && it->is_array() ? &*it : nullptr;
}

// Parses with a nesting and token limit (tinygltf 2.7 recurses once per level of nested "extras").
std::string parseLimited(std::string_view text, json* root) {
  try {
    u64 tokens = 0;
    *root = json::parse(text.begin(), text.end(), [&](int depth, json::parse_event_t, json&) {
      if (depth > kMaxJsonDepth) throw JsonLimitHit{"JSON nested deeper than " + std::to_string(kMaxJsonDepth)};
      if (++tokens > kMaxJsonTokens) throw JsonLimitHit{"JSON has more than " + str(kMaxJsonTokens) + " tokens"};
      return true;
    });
  } catch (const JsonLimitHit& e) { return e.what; } catch (const json::exception& e) {
    std::string what = e.what();
    size_t bracket = what.find("] ");
    return "not valid JSON (" + quoteText(bracket == std::string::npos ? what : what.substr(bracket + 2), 160) + ")";
  }
  return "";
}

bool listsExtension(const json& root, const char* list, const char* name) {
  const json* names = jsonArray(root, list);
  return names && std::find(names->begin(), names->end(), json(name)) != names->end();
}

// An EXT_meshopt_compression fallback buffer: tagged so, or (the extension in use) a placeholder without a
// URI that is not the GLB's BIN chunk (buffer 0 of a .glb).
bool isFallback(const json& b, size_t index, bool binary, bool meshopt) {
  if (!meshopt) return false;
  auto ext = b.find("extensions");
  if (ext != b.end() && ext->is_object()) {
    auto mine = ext->find("EXT_meshopt_compression");
    if (mine != ext->end() && mine->is_object() && mine->value("fallback", json(false)) == json(true)) return true;
  }
  return !b.contains("uri") && (!binary || index > 0);
}

// The integers inside `v` fit tinygltf::Value's int (tinygltf 2.7 casts extension objects' integers to int).
bool integersFit(const json& v) {
  if (v.is_number_integer()) return v.get<int64_t>() >= INT_MIN && v.get<int64_t>() <= INT_MAX;
  if (v.is_number_unsigned()) return v.get<u64>() <= u64(INT_MAX);
  if (!v.is_structured()) return true;
  for (const json& item : v)
    if (!integersFit(item)) return false;
  return true;
}

// The extension objects diffenv reads (compressed geometry, spec-gloss materials) are read from tinygltf's
// copies: refuse one with an integer that would not survive the copy, so that what is checked is the file's.
std::string extensionIntegersFit(const json& root) {
  static const std::pair<const char*, const char*> kRead[] = {{"bufferViews", "EXT_meshopt_compression"},
                                                              {"materials", "KHR_materials_pbrSpecularGlossiness"}};
  auto fits = [](const json& o, const char* name) {
    auto ext = o.is_object() ? o.find("extensions") : o.end();
    return !o.is_object() || ext == o.end() || !ext->is_object() || !ext->contains(name) || integersFit((*ext)[name]);
  };
  for (auto [list, name] : kRead)
    if (const json* items = jsonArray(root, list))
      for (size_t i = 0; i < items->size(); ++i)
        if (!fits((*items)[i], name))
          return std::string(list) + "[" + str(i) + "] " + name + " has an integer beyond 2^31 - 1";
  if (const json* meshes = jsonArray(root, "meshes"))
    for (size_t i = 0; i < meshes->size(); ++i)
      if (const json* prims = (*meshes)[i].is_object() ? jsonArray((*meshes)[i], "primitives") : nullptr)
        for (const json& p : *prims)
          if (!fits(p, "KHR_draco_mesh_compression"))
            return "mesh " + str(i) + " KHR_draco_mesh_compression has an integer beyond 2^31 - 1";
  return "";
}

// tinygltf 2.7 (built without Draco) refuses a primitive whose indices accessor has no bufferView, which a
// KHR_draco_mesh_compression primitive's need not have: its indices move into the extension object, as
// kDracoIndices, where decodeDraco finds them (any value of that key the file itself wrote is dropped).
void moveDracoIndices(json& root, bool* rewrite) {
  auto meshes = root.find("meshes");
  if (meshes == root.end() || !meshes->is_array()) return;
  for (json& mesh : *meshes) {
    auto prims = mesh.is_object() ? mesh.find("primitives") : mesh.end();
    if (!mesh.is_object() || prims == mesh.end() || !prims->is_array()) continue;
    for (json& p : *prims) {
      auto ext = p.is_object() ? p.find("extensions") : p.end();
      if (!p.is_object() || ext == p.end() || !ext->is_object()) continue;
      auto draco = ext->find("KHR_draco_mesh_compression");
      if (draco == ext->end() || !draco->is_object()) continue;
      draco->erase(kDracoIndices);
      if (auto indices = p.find("indices"); indices != p.end()) {
        (*draco)[kDracoIndices] = *indices;
        p.erase(indices);
      }
      *rewrite = true;
    }
  }
}

// Declared sizes against the limit; buffer URIs; fallback buffers replaced by one byte (never read: the
// bufferViews on them are decompressed, gltf_compression.h), which sets *rewrite.
std::string scanBuffers(json& root, bool binary, const GltfLimits& limits, JsonFacts* facts, bool* rewrite) {
  auto buffers = root.find("buffers");
  if (buffers == root.end() || !buffers->is_array()) return "";
  const bool meshopt = listsExtension(root, "extensionsUsed", "EXT_meshopt_compression") ||
                       listsExtension(root, "extensionsRequired", "EXT_meshopt_compression");
  for (size_t i = 0; i < buffers->size(); ++i) {
    json& b = (*buffers)[i];
    if (!b.is_object()) return "buffer " + str(i) + " is not an object";
    auto len = b.find("byteLength");
    if (len != b.end() && len->is_number_unsigned() && len->get<u64>() > u64(limits.maxBufferBytes))
      return "buffer " + str(i) + " declares " + str(len->get<u64>()) + " bytes (limit " +
             str(u64(limits.maxBufferBytes)) + ")";
    if (isFallback(b, i, binary, meshopt)) {
      facts->fallbackBuffers.push_back(int(i));
      b["byteLength"] = 1;
      b["uri"] = "data:application/octet-stream;base64,AA==";
      *rewrite = true;
    }
    facts->bufferUris.push_back(jsonString(b, "uri"));
  }
  return "";
}

// Notes, per image, the material slots that use it (mirroring how tinygltf reads indices): a material with
// KHR_materials_pbrSpecularGlossiness uses its diffuse and specularGlossiness textures instead of the
// metallicRoughness ones.
void markImageRoles(const json& root, JsonFacts* facts) {
  const json* materials = jsonArray(root, "materials");
  const json* textures = jsonArray(root, "textures");
  if (!materials || !textures) return;
  // The image behind textureInfo `key` of object `o`, if it resolves.
  auto mark = [&](const json& o, const char* key, uint8_t role) {
    auto info = o.find(key);
    int texture = -1, source = -1;
    if (info == o.end() || !info->is_object() || !jsonInt(*info, "index", &texture)) return;
    if (texture < 0 || size_t(texture) >= textures->size() || !(*textures)[size_t(texture)].is_object()) return;
    if (jsonInt((*textures)[size_t(texture)], "source", &source) && source >= 0 &&
        size_t(source) < facts->imageRoles.size())
      facts->imageRoles[size_t(source)] |= role;
  };
  for (const json& mat : *materials) {
    if (!mat.is_object()) continue;
    mark(mat, "normalTexture", kNormalImage);
    const json* sg = nullptr;
    if (auto ext = mat.find("extensions"); ext != mat.end() && ext->is_object())
      if (auto it = ext->find("KHR_materials_pbrSpecularGlossiness"); it != ext->end() && it->is_object()) sg = &*it;
    auto pbr = mat.find("pbrMetallicRoughness");
    const json* workflow = sg ? sg : pbr != mat.end() && pbr->is_object() ? &*pbr : nullptr;
    if (!workflow) continue;
    mark(*workflow, sg ? "specularGlossinessTexture" : "metallicRoughnessTexture", kRoughnessImage);
    mark(*workflow, sg ? "diffuseTexture" : "baseColorTexture", kBaseColorImage);
  }
}

// ---------------------------------------------------------------- accessors

u64 componentSize(int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_INT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return 8;
    default: return 0;
  }
}

// Element size including the 4-byte column alignment of small-component matrices.
u64 elementSize(const tinygltf::Accessor& a) {
  u64 cs = componentSize(a.componentType);
  if (a.type == TINYGLTF_TYPE_MAT2 || a.type == TINYGLTF_TYPE_MAT3) {
    u64 rows = a.type == TINYGLTF_TYPE_MAT2 ? 2 : 3;
    return rows * ((cs * rows + 3) / 4 * 4);
  }
  return cs * u64(componentsOf(a.type));
}

// The effective stride: byteStride when the view has one, else the element size.
u64 strideOf(const tinygltf::Model& m, const tinygltf::Accessor& a) {
  u64 s = m.bufferViews[size_t(a.bufferView)].byteStride;
  return s ? s : elementSize(a);
}

std::string checkView(const tinygltf::Model& m, size_t i) {
  const tinygltf::BufferView& v = m.bufferViews[i];
  std::string name = "bufferView " + str(i);
  if (v.buffer < 0 || size_t(v.buffer) >= m.buffers.size())
    return name + " refers to buffer " + std::to_string(v.buffer) + " (there are " + str(m.buffers.size()) + ")";
  u64 end = 0, size = m.buffers[size_t(v.buffer)].data.size();
  if (__builtin_add_overflow(u64(v.byteOffset), u64(v.byteLength), &end) || end > size)
    return name + " runs past the end of buffer " + std::to_string(v.buffer) + " (offset " + str(v.byteOffset) +
           " + length " + str(v.byteLength) + " > " + str(size) + ")";
  if (v.byteStride != 0 && (v.byteStride < 4 || v.byteStride > 252 || v.byteStride % 4 != 0))
    return name + " has byteStride " + str(v.byteStride) + " (must be a multiple of 4 from 4 to 252)";
  return "";
}

// offset + count * elementBytes within a view of viewBytes (tightly packed sparse arrays).
bool packedFits(long long offset, u64 count, u64 elementBytes, u64 viewBytes) {
  u64 bytes = 0, end = 0;
  return offset >= 0 && !__builtin_mul_overflow(count, elementBytes, &bytes) &&
         !__builtin_add_overflow(u64(offset), bytes, &end) && end <= viewBytes;
}

std::string checkSparse(const tinygltf::Model& m, size_t i) {
  const tinygltf::Accessor& a = m.accessors[i];
  std::string name = "accessor " + str(i) + " sparse ";
  const auto& s = a.sparse;
  if (s.count < 1 || u64(s.count) > a.count)
    return name + "count " + std::to_string(s.count) + " is not within 1.." + str(a.count);
  for (int view : {s.indices.bufferView, s.values.bufferView})
    if (view < 0 || size_t(view) >= m.bufferViews.size())
      return name + "refers to bufferView " + std::to_string(view) + " (there are " + str(m.bufferViews.size()) + ")";
  u64 isz = s.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE    ? 1
            : s.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ? 2
            : s.indices.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT   ? 4
                                                                                : 0;
  if (!isz) return name + "indices have componentType " + std::to_string(s.indices.componentType);
  if (!packedFits(s.indices.byteOffset, u64(s.count), isz, m.bufferViews[size_t(s.indices.bufferView)].byteLength))
    return name + "indices run past the end of bufferView " + std::to_string(s.indices.bufferView);
  if (!packedFits(s.values.byteOffset, u64(s.count), elementSize(a),
                  m.bufferViews[size_t(s.values.bufferView)].byteLength))
    return name + "values run past the end of bufferView " + std::to_string(s.values.bufferView);
  return "";
}

std::string checkAccessor(const tinygltf::Model& m, size_t i) {
  const tinygltf::Accessor& a = m.accessors[i];
  std::string name = "accessor " + str(i);
  if (!componentSize(a.componentType)) return name + " has componentType " + std::to_string(a.componentType);
  if (!componentsOf(a.type)) return name + " has an unknown type";
  if (a.bufferView < -1 || a.bufferView >= int(m.bufferViews.size()))
    return name + " refers to bufferView " + std::to_string(a.bufferView) + " (there are " + str(m.bufferViews.size()) +
           ")";
  if (a.bufferView >= 0 && a.count > 0) {
    const tinygltf::BufferView& v = m.bufferViews[size_t(a.bufferView)];
    u64 es = elementSize(a), stride = strideOf(m, a), span = 0, end = 0;
    if (stride < es) return name + " has elements of " + str(es) + " bytes but bufferView stride " + str(stride);
    if (__builtin_mul_overflow(stride, u64(a.count - 1), &span) || __builtin_add_overflow(span, es, &span) ||
        __builtin_add_overflow(span, u64(a.byteOffset), &end) || end > v.byteLength)
      return name + " reads past the end of bufferView " + std::to_string(a.bufferView) + " (offset " +
             str(a.byteOffset) + " + " + str(a.count - 1) + " x " + str(stride) + " + " + str(es) + " > " +
             str(v.byteLength) + ")";
  }
  return a.sparse.isSparse ? checkSparse(m, i) : "";
}

template <class T>
T load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

float toFloat(const unsigned char* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0f : float(*p);
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      float v = load<uint16_t>(p);
      return normalized ? v / 65535.0f : v;
    }
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      float v = float(load<int8_t>(p));
      return normalized ? std::max(v / 127.0f, -1.0f) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      float v = load<int16_t>(p);
      return normalized ? std::max(v / 32767.0f, -1.0f) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return float(load<uint32_t>(p));
    case TINYGLTF_COMPONENT_TYPE_INT: return float(load<int32_t>(p));
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return float(load<double>(p));
    default: return 0.0f;
  }
}

uint32_t toIndex(const unsigned char* p, int componentType) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return load<uint16_t>(p);
    default: return load<uint32_t>(p);
  }
}

const unsigned char* viewStart(const tinygltf::Model& m, int view) {
  const tinygltf::BufferView& v = m.bufferViews[size_t(view)];
  return m.buffers[size_t(v.buffer)].data.data() + v.byteOffset;
}

// Calls put(element, bytes) for every element, dense data first, then the sparse substitutions.
template <class Put>
std::string forEachElement(const tinygltf::Model& m, int index, Put put) {
  if (index < 0 || size_t(index) >= m.accessors.size()) return "accessor " + std::to_string(index) + " does not exist";
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  if (a.bufferView >= 0) {
    const unsigned char* base = viewStart(m, a.bufferView) + a.byteOffset;
    u64 stride = strideOf(m, a);
    for (size_t i = 0; i < a.count; ++i) put(i, base + i * stride);
  }
  if (!a.sparse.isSparse) return "";
  const auto& s = a.sparse;
  const unsigned char* idx = viewStart(m, s.indices.bufferView) + s.indices.byteOffset;
  const unsigned char* val = viewStart(m, s.values.bufferView) + s.values.byteOffset;
  u64 isz = componentSize(s.indices.componentType), es = elementSize(a);
  for (u64 k = 0; k < u64(s.count); ++k) {
    uint32_t target = toIndex(idx + k * isz, s.indices.componentType);
    if (target >= a.count)
      return "accessor " + std::to_string(index) + " sparse index " + str(target) + " is not below count " +
             str(a.count);
    put(target, val + k * es);
  }
  return "";
}

}  // namespace

// ================================================================ public

std::string quoteText(const std::string& text, size_t maxLength) {
  std::string out = "'";
  for (size_t i = 0; i < text.size() && i < maxLength; ++i) out += (unsigned char)text[i] < 0x20 ? '?' : text[i];
  if (text.size() > maxLength) out += "...";
  return out + "'";
}

std::string readRegularFile(const std::string& path, long long maxBytes, std::vector<unsigned char>* out,
                            std::vector<std::string>* opened) {
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (f.fd < 0) return openError(errno);
  if (opened) opened->push_back(path);
  return readOpenFile(f.fd, maxBytes, out);
}

std::string checkGlbContainer(const std::vector<unsigned char>& file, std::string_view* json) {
  auto u32 = [&](size_t at) { return u64(load<uint32_t>(file.data() + at)); };  // GLB is little-endian
  if (file.size() < 12) return "truncated .glb (" + str(file.size()) + " bytes, the header needs 12)";
  if (std::memcmp(file.data(), "glTF", 4) != 0) return "not a binary glTF file (bad magic)";
  if (u32(4) != 2) return "unsupported GLB version " + str(u32(4)) + " (expected 2)";
  u64 length = u32(8);
  if (length > file.size())
    return "truncated .glb (the header says " + str(length) + " bytes, the file has " + str(file.size()) + ")";
  if (length < 20) return "truncated .glb (no room for the JSON chunk header)";
  u64 jsonLength = u32(12), jsonEnd = 20 + jsonLength;
  if (u32(16) != 0x4E4F534Aull) return "the first GLB chunk is not JSON";
  if (jsonLength == 0) return "the GLB JSON chunk is empty";
  if (jsonEnd > length) return "truncated .glb (the JSON chunk runs past byte " + str(length) + ")";
  if (jsonEnd < length) {
    if (jsonEnd + 8 > length) return "truncated .glb (incomplete BIN chunk header)";
    u64 binLength = u32(size_t(jsonEnd)), binType = u32(size_t(jsonEnd) + 4);
    if (binType != 0x004E4942ull) return "the second GLB chunk is not BIN";
    if (jsonEnd + 8 + binLength > length)
      return "truncated .glb (the BIN chunk of " + str(binLength) + " bytes runs past byte " + str(length) + ")";
  }
  *json = std::string_view(reinterpret_cast<const char*>(file.data()) + 20, size_t(jsonLength));
  return "";
}

std::vector<unsigned char> replaceGlbJson(const std::vector<unsigned char>& file, const std::string& text) {
  const u64 oldEnd = 20 + u64(load<uint32_t>(file.data() + 12));
  std::string padded = text;
  while (padded.size() % 4) padded += ' ';
  std::vector<unsigned char> out(file.begin(), file.begin() + 20);
  out.insert(out.end(), padded.begin(), padded.end());
  out.insert(out.end(), file.begin() + long(oldEnd), file.begin() + long(load<uint32_t>(file.data() + 8)));
  auto put = [&](size_t at, u64 v) {
    const uint32_t w = uint32_t(v);
    std::memcpy(out.data() + at, &w, 4);
  };
  put(8, out.size());
  put(12, padded.size());
  return out;
}

std::string prescanJson(std::string_view text, bool binary, const GltfLimits& limits, JsonFacts* facts) {
  json root;
  std::string problem = parseLimited(text, &root);
  if (!problem.empty()) return problem;
  if (!root.is_object()) return "the JSON root is not an object";
  bool rewrite = false;
  moveDracoIndices(root, &rewrite);
  if (!(problem = extensionIntegersFit(root)).empty()) return problem;
  if (!(problem = scanBuffers(root, binary, limits, facts, &rewrite)).empty()) return problem;
  if (const json* images = jsonArray(root, "images"))
    for (const json& img : *images) facts->imageUris.push_back(img.is_object() ? jsonString(img, "uri") : "");
  facts->imageRoles.assign(facts->imageUris.size(), 0);
  markImageRoles(root, facts);
  if (rewrite) facts->rewrittenJson = root.dump();
  return "";
}

uint8_t rolesLoaded(const SceneContent& content) {
  return uint8_t(kRoughnessImage | (content.normalMaps ? kNormalImage : 0) | (content.baseColor ? kBaseColorImage : 0));
}

std::string urlDecodeLikeTinygltf(const std::string& uri) {
  auto hex = [](unsigned char c) -> unsigned char {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;  // tinygltf turns a bad digit into 0, so "%zz" is a NUL byte
  };
  std::string out;
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && uri.size() > i + 2) {
      out += char((hex((unsigned char)uri[i + 1]) << 4) | hex((unsigned char)uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

tinygltf::FsCallbacks sandboxCallbacks(Sandbox* box) {
  tinygltf::FsCallbacks cb{};
  cb.FileExists = &sandboxExists;
  cb.ExpandFilePath = &sandboxExpand;
  cb.ReadWholeFile = &sandboxRead;
  cb.WriteWholeFile = &sandboxWrite;
  cb.user_data = box;
  return cb;
}

std::string sandboxKey(const Sandbox& box, const std::string& decodedUri) {
  return (fs::path(box.folder) / decodedUri).lexically_normal().string();
}

std::string validateStructure(const tinygltf::Model& m, const GltfLimits& limits) {
  for (size_t i = 0; i < m.buffers.size(); ++i)
    if (m.buffers[i].data.size() > u64(limits.maxBufferBytes))
      return "buffer " + str(i) + " has " + str(m.buffers[i].data.size()) + " bytes (limit " +
             str(u64(limits.maxBufferBytes)) + ")";
  for (size_t i = 0; i < m.bufferViews.size(); ++i) {
    std::string problem = checkView(m, i);
    if (!problem.empty()) return problem;
  }
  for (size_t i = 0; i < m.accessors.size(); ++i) {
    std::string problem = checkAccessor(m, i);
    if (!problem.empty()) return problem;
  }
  return "";
}

int componentsOf(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    case TINYGLTF_TYPE_VEC4:
    case TINYGLTF_TYPE_MAT2: return 4;
    case TINYGLTF_TYPE_MAT3: return 9;
    case TINYGLTF_TYPE_MAT4: return 16;
    default: return 0;
  }
}

std::string readFloats(const tinygltf::Model& m, int index, std::vector<float>* out) {
  if (index < 0 || size_t(index) >= m.accessors.size()) return "accessor " + std::to_string(index) + " does not exist";
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  if (a.type == TINYGLTF_TYPE_MAT2 || a.type == TINYGLTF_TYPE_MAT3) return "matrix accessors are not read";
  size_t comps = size_t(componentsOf(a.type)), cs = size_t(componentSize(a.componentType));
  out->assign(a.count * comps, 0.0f);
  return forEachElement(m, index, [&](size_t i, const unsigned char* p) {
    for (size_t c = 0; c < comps; ++c) (*out)[i * comps + c] = toFloat(p + c * cs, a.componentType, a.normalized);
  });
}

std::string readIndices(const tinygltf::Model& m, int index, std::vector<uint32_t>* out) {
  if (index < 0 || size_t(index) >= m.accessors.size()) return "accessor " + std::to_string(index) + " does not exist";
  const tinygltf::Accessor& a = m.accessors[size_t(index)];
  out->assign(a.count, 0u);
  return forEachElement(m, index, [&](size_t i, const unsigned char* p) { (*out)[i] = toIndex(p, a.componentType); });
}

std::string bufferViewBytes(const tinygltf::Model& m, int view, const unsigned char** data, size_t* size) {
  if (view < 0 || size_t(view) >= m.bufferViews.size())
    return "bufferView " + std::to_string(view) + " does not exist (there are " + str(m.bufferViews.size()) + ")";
  std::string problem = checkView(m, size_t(view));
  if (!problem.empty()) return problem;
  *data = viewStart(m, view);
  *size = m.bufferViews[size_t(view)].byteLength;
  return "";
}

}  // namespace diffenv::gltf
