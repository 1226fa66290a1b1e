// Scene validation and texture lookup (glTF 2.0 sampler semantics, section 3.8.4).
#include "scenes/scene.h"

#include <cmath>

#include "core/error.h"

namespace codedvo::scenes {

int WrapIndex(int i, int n, Wrap wrap) {
  switch (wrap) {
    case Wrap::kClamp:
      return i < 0 ? 0 : (i >= n ? n - 1 : i);
    case Wrap::kMirror: {
      const int period = 2 * n;
      int m = i % period;
      if (m < 0) m += period;
      return m < n ? m : period - 1 - m;
    }
    case Wrap::kRepeat:
    default: {
      int m = i % n;
      return m < 0 ? m + n : m;
    }
  }
}

namespace {

bool Finite(Vec3f v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

}  // namespace

std::array<float, 4> Texture::Sample(Vec2f uv) const {
  if (width <= 0 || height <= 0) return {1.0f, 1.0f, 1.0f, 1.0f};
  return FilterTexels<4>(uv, width, height, wrap_s, wrap_t, nearest, [this](int x, int y, int c) {
    return texels[(static_cast<size_t>(y) * width + x) * 4 + c];
  });
}

Vec2f TextureRef::Transform(Vec2f uv) const {
  const float su = uv.x * scale.x;
  const float sv = uv.y * scale.y;
  // No trigonometry per lookup for the usual rotation +0 (cos 0 = 1 and sin 0 = +0 exactly).
  const bool none = rotation == 0.0f && !std::signbit(rotation);
  const float c = none ? 1.0f : std::cos(rotation);
  const float s = none ? 0.0f : std::sin(rotation);
  return {offset.x + c * su + s * sv, offset.y - s * su + c * sv};
}

void Scene::Check() const {
  const std::string where = "scene '" + name + "': ";
  Ensure(normals.size() == positions.size() && uvs.size() == positions.size(),
         where + "positions, normals and uvs differ in count");
  Ensure(tangents.size() == tangent_signs.size() &&
             (tangents.empty() || tangents.size() == positions.size()),
         where + "tangents must be absent or one (with its sign) per position");
  // Per vertex and triangle: the messages are built only on failure.
  for (const Vec3f& p : positions) {
    if (!Finite(p)) throw Error(where + "a vertex position is not finite");
  }
  for (const Triangle& t : triangles) {
    for (uint32_t v : t.v) {
      if (v >= positions.size()) throw Error(where + "a triangle index is out of range");
    }
    if (t.material < 0 || t.material >= static_cast<int>(materials.size()))
      throw Error(where + "a triangle's material is out of range");
  }
  const auto check_ref = [&](const TextureRef& ref, const Material& m) {
    Ensure(ref.texture < static_cast<int>(textures.size()),
           where + "material '" + m.name + "' refers to a missing texture");
  };
  for (const Material& m : materials) {
    check_ref(m.base_color_texture, m);
    check_ref(m.metallic_roughness_texture, m);
    check_ref(m.emission_texture, m);
    check_ref(m.normal_texture, m);
    check_ref(m.transmission_texture, m);
    Ensure(Finite(m.base_color) && Finite(m.emission) && std::isfinite(m.metallic) &&
               std::isfinite(m.roughness) && std::isfinite(m.alpha) &&
               std::isfinite(m.alpha_cutoff) && std::isfinite(m.transmission),
           where + "material '" + m.name + "' has a non-finite value");
  }
  for (const Texture& t : textures)
    Ensure(t.texels.size() == static_cast<size_t>(t.width) * t.height * 4,
           where + "texture '" + t.name + "' has the wrong number of texels");
  for (const Light& l : lights)
    Ensure(Finite(l.position) && Finite(l.direction) && Finite(l.intensity),
           where + "light '" + l.name + "' has a non-finite value");
}

void Scene::Bounds(Vec3f* lower, Vec3f* upper) const {
  *lower = Vec3f{};
  *upper = Vec3f{};
  if (positions.empty()) return;
  *lower = *upper = positions[0];
  for (const Vec3f& p : positions) {
    *lower = Min(*lower, p);
    *upper = Max(*upper, p);
  }
}

bool Scene::HasLights() const {
  if (!lights.empty()) return true;
  for (const Material& m : materials)
    if (MaxComponent(m.emission) > 0.0f) return true;
  return false;
}

}  // namespace codedvo::scenes
