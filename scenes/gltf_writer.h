// Writes a Scene as a binary glTF 2.0 file (.glb) that Blender, three.js and this project's
// loader read: one mesh with one primitive per material, PNG textures embedded in the binary
// chunk, KHR_materials_emissive_strength for emission above 1, KHR_texture_transform and
// KHR_lights_punctual where used.
#pragma once

#include <filesystem>

#include "scenes/scene.h"

namespace codedvo::scenes {

// Writes scene to path (.glb), atomically. Colour textures (base colour, emission) are stored as
// 8-bit sRGB PNGs and metallic-roughness textures as linear 8-bit PNGs, so a round trip through
// LoadGltfScene reproduces them to 8-bit precision. Throws codedvo::Error naming the file.
void WriteGlb(const Scene& scene, const std::filesystem::path& path);

}  // namespace codedvo::scenes
