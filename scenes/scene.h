// The renderer's scene: world-space triangles (metres, glTF frame, +Y up), glTF PBR
// metallic-roughness materials, textures decoded to linear floats, and punctual lights. Colour
// values are the spectral quantities at the three radiance wavelengths 610 / 530 / 470 nm
// (channels R, G, B); see renderer/README.md.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "scenes/vec.h"

namespace codedvo::scenes {

// How texture coordinates outside [0, 1] map back (glTF sampler wrap modes).
enum class Wrap { kRepeat, kClamp, kMirror };

// Maps texel coordinate i (may be outside [0, n)) into [0, n) by the wrap mode.
int WrapIndex(int i, int n, Wrap wrap);

// A decoded texture: RGBA texels, row-major from the image's top row, already linear (sRGB
// images used as colour are decoded when loaded).
struct Texture {
  std::string name;           // Source image name or URI (for messages).
  int width = 0;              // Texels per row.
  int height = 0;             // Rows.
  std::vector<float> texels;  // width * height * 4 values, linear.
  Wrap wrap_s = Wrap::kRepeat;
  Wrap wrap_t = Wrap::kRepeat;
  bool nearest = false;  // Nearest-texel lookup instead of bilinear.

  // Bilinear (or nearest) RGBA lookup at texture coordinate uv (glTF: v down the image).
  std::array<float, 4> Sample(Vec2f uv) const;
};

// A texture reference of a material slot, with KHR_texture_transform applied as
//   uv' = offset + R(rotation) * (scale * uv),  R = [cos sin; -sin cos].
struct TextureRef {
  int texture = -1;  // Index into Scene::textures, -1 for none.
  Vec2f offset;
  Vec2f scale = {1.0f, 1.0f};
  float rotation = 0.0f;  // Radians.

  bool Valid() const { return texture >= 0; }
  Vec2f Transform(Vec2f uv) const;
};

// glTF 2.0 PBR metallic-roughness (glTF spec section 3.9.2), emission already multiplied by
// KHR_materials_emissive_strength.
struct Material {
  std::string name;
  Vec3f base_color = {1.0f, 1.0f, 1.0f};  // Linear base colour factor.
  TextureRef base_color_texture;          // Multiplies base_color (decoded from sRGB).
  float metallic = 1.0f;                  // glTF default 1.
  float roughness = 1.0f;                 // Perceptual roughness; GGX alpha = roughness^2.
  TextureRef metallic_roughness_texture;  // B = metallic, G = roughness (linear).
  Vec3f emission;                         // Emitted radiance (factor * strength).
  TextureRef emission_texture;            // Multiplies emission (decoded from sRGB).
  bool double_sided = false;              // Emits from both faces when true.
};

// One triangle: vertex indices into Scene's vertex arrays and a material index.
struct Triangle {
  std::array<uint32_t, 3> v = {0, 0, 0};  // Counter-clockwise = front face (glTF).
  int material = 0;
};

// KHR_lights_punctual, in world space. Intensity in the renderer's radiance units: radiant
// intensity (radiance x m^2) for point and spot lights, irradiance for directional lights.
struct Light {
  enum class Type { kPoint, kSpot, kDirectional };
  Type type = Type::kPoint;
  std::string name;
  Vec3f position;                         // Metres (point, spot).
  Vec3f direction = {0.0f, 0.0f, -1.0f};  // Unit; the direction the light travels.
  Vec3f intensity = {1.0f, 1.0f, 1.0f};   // colour * intensity.
  float inner_cone_rad = 0.0f;            // Spot: full intensity inside this angle.
  float outer_cone_rad = 0.7853982f;      // Spot: zero intensity outside this angle.
};

struct Scene {
  std::string name;              // Source (file or builtin name).
  std::vector<Vec3f> positions;  // World space, metres.
  std::vector<Vec3f> normals;    // Unit shading normals, one per position.
  std::vector<Vec2f> uvs;        // TEXCOORD_0, one per position (0 when absent).
  std::vector<Triangle> triangles;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Light> lights;
  std::vector<std::string> warnings;  // Loader warnings for the caller to show (not printed).

  // Throws codedvo::Error if indices, materials or textures are out of range, arrays disagree
  // in size, or a value is not finite.
  void Check() const;
  // Axis-aligned bounds of all positions; lower = upper = 0 for an empty scene.
  void Bounds(Vec3f* lower, Vec3f* upper) const;
  // True if any material emits or any punctual light exists.
  bool HasLights() const;
};

}  // namespace codedvo::scenes
