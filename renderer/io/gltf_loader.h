// gltf_loader.h — loads .gltf/.glb into the scene model, refusing anything unsafe with a one-line error.
#pragma once
#include <string>
#include <vector>

#include "renderer/core/result.h"
#include "renderer/core/scene.h"

namespace diffenv {

struct GltfLimits {
  long long maxFileBytes = 512ll << 20;    // the .gltf/.glb itself and each external buffer or image
  long long maxBufferBytes = 512ll << 20;  // each buffer
  long long maxTriangles = 16ll << 20;     // whole scene
  int maxImageDimension = 8192;            // textures, per side
  long long maxImagePixels = 32ll << 20;
  int maxNodeDepth = 256;
};

// Loads the default scene (or scene 0) of a glTF 2.0 file: triangles of every mesh reached from the
// scene's nodes, transformed to world space; normals generated when missing; roughnessFactor and the
// metallicRoughness texture's G channel; with `content`, normal maps (normalTexture and its scale, tangents
// from TANGENT or generated MikkTSpace-style) and the base colour (factor and texture). KHR_texture_transform
// and KHR_mesh_quantization are supported; any other required extension is refused. Images that `content`
// does not use are never opened. External URIs are confined to the model's folder.
// `openedFiles`, when given, receives every path the loader read (for confinement tests).
Result<Scene> loadGltf(const std::string& path, const GltfLimits& limits = {},
                       std::vector<std::string>* openedFiles = nullptr, const SceneContent& content = {});

}  // namespace diffenv
