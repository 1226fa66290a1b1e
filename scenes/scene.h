// The renderer's scene: world-space triangles (metres, glTF frame, +Y up), glTF PBR
// metallic-roughness materials, textures decoded to linear floats, and punctual lights. Colour
// values are the spectral quantities at the three radiance wavelengths 610 / 530 / 470 nm
// (channels R, G, B); see renderer/README.md.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/enum_names.h"
#include "scenes/vec.h"

namespace codedvo::scenes {

// How texture coordinates outside [0, 1] map back (glTF sampler wrap modes).
enum class Wrap { kRepeat, kClamp, kMirror };

// Maps texel coordinate i (may be outside [0, n)) into [0, n) by the wrap mode.
int WrapIndex(int i, int n, Wrap wrap);

// Filters a width x height texel grid at texture coordinate uv (glTF: texel centres at
// (i + 0.5) / n, v down the image): bilinear, or the nearest texel, wrapped per axis.
// texel(x, y, c) returns channel c of texel (x, y). Texture::Sample and the renderer's compact
// textures both filter through this, so they agree bit for bit whatever the texel storage.
template <int kChannels, typename TexelFn>
std::array<float, kChannels> FilterTexels(Vec2f uv, int width, int height, Wrap wrap_s, Wrap wrap_t,
                                          bool nearest, const TexelFn& texel) {
  // Repeat wraps the coordinate first so that the texel indices need no integer modulo.
  if (wrap_s == Wrap::kRepeat) uv.x -= std::floor(uv.x);
  if (wrap_t == Wrap::kRepeat) uv.y -= std::floor(uv.y);
  const float fx = uv.x * width - 0.5f;
  const float fy = uv.y * height - 0.5f;
  const auto index = [](int i, int n, Wrap wrap) {
    return (i >= 0 && i < n) ? i : WrapIndex(i, n, wrap);
  };
  std::array<float, kChannels> out{};
  if (nearest) {
    const int x = index(static_cast<int>(std::floor(fx + 0.5f)), width, wrap_s);
    const int y = index(static_cast<int>(std::floor(fy + 0.5f)), height, wrap_t);
    for (int c = 0; c < kChannels; ++c)
      out[c] = texel(x, y, c);
    return out;
  }
  const float x0f = std::floor(fx);
  const float y0f = std::floor(fy);
  const float ax = fx - x0f;
  const float ay = fy - y0f;
  const int x0 = static_cast<int>(x0f);
  const int y0 = static_cast<int>(y0f);
  const int xs[2] = {index(x0, width, wrap_s), index(x0 + 1, width, wrap_s)};
  const int ys[2] = {index(y0, height, wrap_t), index(y0 + 1, height, wrap_t)};
  const float wx[2] = {1.0f - ax, ax};
  const float wy[2] = {1.0f - ay, ay};
  for (int j = 0; j < 2; ++j) {
    for (int i = 0; i < 2; ++i) {
      const float w = wx[i] * wy[j];
      for (int c = 0; c < kChannels; ++c)
        out[c] += w * texel(xs[i], ys[j], c);
    }
  }
  return out;
}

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
// glTF alphaMode: how the base colour's alpha (factor x texture) covers the surface.
enum class AlphaMode {
  kOpaque,  // Alpha ignored.
  kMask,    // Present where alpha >= alpha_cutoff, a hole elsewhere (leaves, fences, decals).
  kBlend,   // Present with probability alpha (stochastic transparency: unbiased on average).
};

// glTF's names of the alpha modes (material.alphaMode).
inline constexpr EnumEntry<AlphaMode> kAlphaModeNames[] = {
    {AlphaMode::kOpaque, "OPAQUE"}, {AlphaMode::kMask, "MASK"}, {AlphaMode::kBlend, "BLEND"}};

struct Material {
  std::string name;
  Vec3f base_color = {1.0f, 1.0f, 1.0f};      // Linear base colour factor.
  TextureRef base_color_texture;              // Multiplies base_color (decoded from sRGB).
  float metallic = 1.0f;                      // glTF default 1.
  float roughness = 1.0f;                     // Perceptual roughness; GGX alpha = roughness^2.
  TextureRef metallic_roughness_texture;      // B = metallic, G = roughness (linear).
  Vec3f emission;                             // Emitted radiance (factor * strength).
  TextureRef emission_texture;                // Multiplies emission (decoded from sRGB).
  bool double_sided = false;                  // Emits from both faces when true.
  TextureRef normal_texture;                  // Tangent-space normals (linear), or none.
  float normal_scale = 1.0f;                  // Scales the texture normal's x and y (glTF).
  AlphaMode alpha_mode = AlphaMode::kOpaque;  // glTF alphaMode.
  float alpha = 1.0f;                         // Base colour factor alpha (x texture alpha).
  float alpha_cutoff = 0.5f;                  // kMask threshold (glTF alphaCutoff).
  // KHR_materials_transmission, as thin untinted glass: rays pass straight through with
  // probability transmission (factor x texture R), and see an opaque surface otherwise.
  float transmission = 0.0f;
  TextureRef transmission_texture;  // R channel (linear) multiplies transmission.

  // Whether rays may pass through the surface (alpha mask or blend, or transmission).
  bool IsCutout() const { return alpha_mode != AlphaMode::kOpaque || transmission > 0.0f; }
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

// KHR_lights_punctual's names of the light types (light.type), read and written.
inline constexpr EnumEntry<Light::Type> kLightTypeNames[] = {
    {Light::Type::kPoint, "point"},
    {Light::Type::kSpot, "spot"},
    {Light::Type::kDirectional, "directional"}};

struct Scene {
  std::string name;              // Source (file or builtin name).
  std::vector<Vec3f> positions;  // World space, metres.
  std::vector<Vec3f> normals;    // Unit shading normals, one per position.
  std::vector<Vec2f> uvs;        // TEXCOORD_0, one per position (0 when absent).
  // Normal mapping frame, one per position, or both empty (no normal maps): unit tangent along
  // +u and the sign w of the bitangent b = w (normal x tangent), which points along -v (up the
  // image, glTF's convention for normal textures).
  std::vector<Vec3f> tangents;
  std::vector<float> tangent_signs;
  std::vector<Triangle> triangles;
  std::vector<Material> materials;
  std::vector<Texture> textures;
  std::vector<Light> lights;
  std::vector<std::string> warnings;  // Loader warnings for the caller to show (not printed).

  // TEXCOORD_0 at the point of t with barycentric weights b1, b2 of vertices 1 and 2.
  Vec2f Uv(const Triangle& t, float b1, float b2) const {
    const float b0 = 1.0f - b1 - b2;
    return {b0 * uvs[t.v[0]].x + b1 * uvs[t.v[1]].x + b2 * uvs[t.v[2]].x,
            b0 * uvs[t.v[0]].y + b1 * uvs[t.v[1]].y + b2 * uvs[t.v[2]].y};
  }
  // Throws codedvo::Error if indices, materials or textures are out of range, arrays disagree
  // in size, or a value is not finite.
  void Check() const;
  // Axis-aligned bounds of all positions; lower = upper = 0 for an empty scene.
  void Bounds(Vec3f* lower, Vec3f* upper) const;
  // True if any material emits or any punctual light exists.
  bool HasLights() const;
};

}  // namespace codedvo::scenes
