// Procedural indoor scenes of real size, deterministic from a seed: builtin:livingroom,
// builtin:diningroom and builtin:corridor. Furniture is assembled from boxes; every surface has
// a procedural texture (wood, tiles, plaster noise, wallpaper, posters, fabric) with enough
// structure at several scales for ORB features; ceiling area lights and a window light the room.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenes/scene.h"

namespace codedvo::scenes {

// The names MakeBuiltinScene accepts, without the "builtin:" prefix.
std::vector<std::string> BuiltinSceneNames();

// Builds the named scene (e.g. "livingroom"). The same name and seed give the same scene, bit
// for bit. Throws codedvo::Error listing the valid names for an unknown one.
Scene MakeBuiltinScene(const std::string& name, uint64_t seed);

// A scene from a source string: "builtin:NAME" (seeded) or a .gltf/.glb path (scaled).
struct SceneSourceOptions {
  uint64_t seed = 1;   // Seed of builtin scenes.
  double scale = 1.0;  // Metres per file unit of glTF files (0.001 for millimetres).
};
Scene LoadSceneSource(const std::string& source, const SceneSourceOptions& options);

}  // namespace codedvo::scenes
