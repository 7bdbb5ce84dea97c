// scene.h — the scene model: exactly what the shading uses (world-space triangles, roughness sources, bounds).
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

// A roughness texture: the G channel of a glTF metallicRoughness texture, 8 bits, linear.
struct RoughnessTexture {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> texels;  // row-major, row 0 = texture coordinate v = 0
  Wrap wrapS = Wrap::Repeat;
  Wrap wrapT = Wrap::Repeat;
  std::string name;
};

struct Material {
  float roughnessFactor = 1.0f;  // glTF pbrMetallicRoughness.roughnessFactor
  int roughnessTexture = -1;     // index into Scene::textures, or -1
  bool doubleSided = false;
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
  Bounds bounds;
};

struct Scene {
  std::string name;  // file name, or "sphere"
  std::vector<Primitive> primitives;
  std::vector<Material> materials;
  std::vector<RoughnessTexture> textures;
  Bounds bounds;
  float radius = 0.0f;                // of the smallest sphere about bounds.center() holding every vertex
  std::vector<std::string> warnings;  // repairs made at load (skipped triangles, generated normals, ...)
};

// The built-in scene: a UV sphere of radius 1 at the origin with UVs (u around +Y, v from the top).
Scene makeSphereScene(int segments = 128, int rings = 64);

// Recomputes Primitive::bounds, Scene::bounds and Scene::radius from the vertices.
void updateBounds(Scene& scene);

}  // namespace diffenv
