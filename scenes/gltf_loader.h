// glTF 2.0 loader (.gltf with external or embedded buffers, .glb) built on tinygltf, with
// images decoded by OpenImageIO. Flattens the default scene's node hierarchy into world-space
// triangles (Khronos glTF 2.0 spec, sections 3.5 nodes and 3.7 meshes).
#pragma once

#include <filesystem>

#include "scenes/scene.h"

namespace codedvo::scenes {

struct GltfLoadOptions {
  // Metres per file unit, applied to all positions (0.001 for a file in millimetres).
  double scale = 1.0;

  // Throws codedvo::Error if scale is not positive and finite.
  void Check() const;
};

// Loads a .gltf or .glb file. Supports node hierarchies (TRS and matrix), indexed and
// non-indexed triangles (modes TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN), POSITION, NORMAL
// (computed when absent), TEXCOORD_0, PBR metallic-roughness with textures,
// KHR_materials_emissive_strength, KHR_lights_punctual, KHR_texture_transform,
// KHR_mesh_quantization and EXT_meshopt_compression. Lines and points are skipped with one
// warning; an unsupported optional extension is a warning (in Scene::warnings). Throws
// codedvo::Error naming the file for a missing, corrupt or truncated file, a missing or
// undecodable texture image, an unsupported required extension, or a malformed accessor.
Scene LoadGltfScene(const std::filesystem::path& path, const GltfLoadOptions& options = {});

}  // namespace codedvo::scenes
