// scene.h — the scene model: exactly what the shading uses (world-space triangles, material textures, bounds).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace diffenv {

struct Vertex {
  glm::vec3 position;  // world space (node transforms are applied at load)
  glm::vec3 normal;    // world space, unit length
  glm::vec2 uv;        // TEXCOORD_0, or (0, 0) when the primitive has none
};
static_assert(sizeof(Vertex) == 32);

enum class Wrap : uint8_t { Repeat, ClampToEdge, MirroredRepeat };

// A material texture, 8 bits per channel, row-major, row 0 = texture coordinate v = 0. One channel: a
// roughness texture (the G channel of a glTF metallicRoughness texture, linear). Four: a normal map (RGB
// linear, A = 255) or a base colour texture (RGBA, sRGB-encoded: decoded to linear before filtering).
struct Texture {
  int width = 0;
  int height = 0;
  int channels = 1;   // 1 or 4
  bool srgb = false;  // the colour channels are sRGB-encoded (base colour)
  std::vector<uint8_t> texels;
  Wrap wrapS = Wrap::Repeat;
  Wrap wrapT = Wrap::Repeat;
  std::string name;
};

// The linear value of an 8-bit sRGB code (the Vulkan spec's transfer function) in 16-bit fixed point,
// round(65535 x linear): how base colour textures are stored on the GPU and read by the CPU reference alike
// (lavapipe filters 8-bit sRGB textures to 8-bit results; docs/numerics.md, "Normal maps").
uint16_t srgbToLinear16(uint8_t code);

// A texture slot's coordinates (KHR_texture_transform): uv' = (row0 . (u, v, 1), row1 . (u, v, 1)), the
// extension's translation x rotation x scale; identity without it.
struct UvTransform {
  glm::vec3 row0{1.0f, 0.0f, 0.0f};
  glm::vec3 row1{0.0f, 1.0f, 0.0f};
  glm::vec2 apply(glm::vec2 uv) const {
    return {row0.x * uv.x + row0.y * uv.y + row0.z, row1.x * uv.x + row1.y * uv.y + row1.z};
  }
  bool identity() const { return row0 == glm::vec3(1.0f, 0.0f, 0.0f) && row1 == glm::vec3(0.0f, 1.0f, 0.0f); }
};

// The roughness t of a material: roughnessOffset + roughnessFactor x texel (the texture's one channel) with a
// roughness texture, roughnessFactor without. Metal-rough: offset 0, factor roughnessFactor, texel = G.
// KHR_materials_pbrSpecularGlossiness (t = 1 - glossinessFactor x A of specularGlossinessTexture): with the
// texture, offset 1 - glossinessFactor, factor glossinessFactor and texel = 255 - A (stored so at load);
// without it, offset 0 and factor 1 - glossinessFactor.
// Each texture slot reads the UV set its textureInfo names (texCoord, or KHR_texture_transform's override):
// 0 = TEXCOORD_0, 1 = TEXCOORD_1 (Primitive::uv1).
struct Material {
  float roughnessFactor = 1.0f;  // glTF pbrMetallicRoughness.roughnessFactor (see above for spec-gloss)
  float roughnessOffset = 0.0f;
  int roughnessTexture = -1;  // index into Scene::textures (1 channel), or -1
  UvTransform roughnessUv;
  int roughnessSet = 0;
  int normalTexture = -1;    // glTF normalTexture: index into Scene::textures (4 channels), or -1 (none, not loaded)
  float normalScale = 1.0f;  // normalTexture.scale: multiplies the map's x and y
  UvTransform normalUv;
  int normalSet = 0;
  glm::vec4 baseColorFactor{1.0f};  // linear RGBA (spec-gloss: diffuseFactor); loaded for --tint basecolor
  int baseColorTexture = -1;        // index into Scene::textures (4 channels, sRGB; spec-gloss: diffuseTexture), or -1
  UvTransform baseColorUv;
  int baseColorSet = 0;
  bool doubleSided = false;
  // Whether a texture it holds reads TEXCOORD_1 (so its primitives carry Primitive::uv1).
  bool readsUv1() const {
    return (roughnessTexture >= 0 && roughnessSet == 1) || (normalTexture >= 0 && normalSet == 1) ||
           (baseColorTexture >= 0 && baseColorSet == 1);
  }
};

// What a loader reads beyond geometry and roughness: only what the shading will use.
struct SceneContent {
  bool normalMaps = true;  // normal textures and the tangents they need (TANGENT, or generated)
  bool baseColor = false;  // baseColorFactor and the base colour textures (--tint basecolor)
  bool covers(const SceneContent& want) const {
    return (normalMaps || !want.normalMaps) && (baseColor || !want.baseColor);
  }
};

struct Bounds {
  glm::vec3 min{1e30f};
  glm::vec3 max{-1e30f};
  bool empty() const { return min.x > max.x; }
  void add(glm::vec3 p) {
    min = glm::min(min, p);
    max = glm::max(max, p);
  }
  void add(const Bounds& b) {
    if (!b.empty()) {
      add(b.min);
      add(b.max);
    }
  }
  glm::vec3 center() const { return empty() ? glm::vec3(0.0f) : 0.5f * (min + max); }
  float radius() const { return empty() ? 1.0f : 0.5f * glm::length(max - min); }
};

// Triangles that share a material. Counter-clockwise front faces after the node transform.
struct Primitive {
  std::vector<Vertex> vertices;
  std::vector<uint32_t> indices;  // always indexed, 3 per triangle, every value < vertices.size()
  int material = -1;              // index into Scene::materials, or -1 for the default material
  bool hasUv = false;             // false: the shader maps UVs spherically about bounds.center()
  // TEXCOORD_1 per vertex, only where the material reads a texture with it (Material::readsUv1) and the
  // primitive has it; empty otherwise, and then the slots that name set 1 read Vertex::uv (set 0) instead.
  std::vector<glm::vec2> uv1;
  // Per vertex where the material has a normal map (else empty): the unit world-space tangent along +u of
  // the normal map's (transformed) UVs, perpendicular to the normal, and in w the bitangent's sign:
  // bitangent = w * cross(normal, tangent), w = +-1.
  std::vector<glm::vec4> tangents;
  Bounds bounds;
};

// A camera of the file (glTF `cameras` reached from the scene's nodes), in world space after its node transform.
struct SceneCamera {
  std::string name;                    // the camera's name, else its node's, else "camera N"
  glm::dvec3 eye{0.0};                 // position
  glm::dvec3 forward{0.0, 0.0, -1.0};  // unit view direction (the node's -Z)
  glm::dvec3 up{0.0, 1.0, 0.0};        // unit (the node's +Y)
  bool orthographic = false;
  double yfovDeg = 0.0;  // perspective: vertical field of view
  double ymag = 0.0;     // orthographic: half the view's height (world units)
};

struct Scene {
  std::string name;  // file name, or "sphere"
  std::vector<Primitive> primitives;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  SceneContent content;  // what the loader read (a scene made in code holds everything it has)
  Bounds bounds;
  float radius = 0.0f;                // of the smallest sphere about bounds.center() holding every vertex
  std::vector<std::string> warnings;  // repairs made at load (skipped triangles, generated normals, ...)
  std::vector<SceneCamera> cameras;   // in the order the scene's nodes reach them (depth first)
  std::vector<std::string> sourceFiles;  // the files the loader read, canonical (the viewer reloads when they change)
};

// The built-in scene: a UV sphere of radius 1 at the origin with UVs (u around +Y, v from the top).
Scene makeSphereScene(int segments = 128, int rings = 64);

// Recomputes Primitive::bounds, Scene::bounds and Scene::radius from the vertices.
void updateBounds(Scene& scene);

}  // namespace diffenv
