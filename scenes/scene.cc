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
  std::array<float, 4> out = {1.0f, 1.0f, 1.0f, 1.0f};
  if (width <= 0 || height <= 0) return out;
  // Repeat wraps the coordinate first so that the texel indices need no integer modulo.
  if (wrap_s == Wrap::kRepeat) uv.x -= std::floor(uv.x);
  if (wrap_t == Wrap::kRepeat) uv.y -= std::floor(uv.y);
  const float fx = uv.x * width - 0.5f;
  const float fy = uv.y * height - 0.5f;
  const auto index = [](int i, int n, Wrap wrap) {
    return (i >= 0 && i < n) ? i : WrapIndex(i, n, wrap);
  };
  if (nearest) {
    const int x = index(static_cast<int>(std::floor(fx + 0.5f)), width, wrap_s);
    const int y = index(static_cast<int>(std::floor(fy + 0.5f)), height, wrap_t);
    const float* t = &texels[(static_cast<size_t>(y) * width + x) * 4];
    return {t[0], t[1], t[2], t[3]};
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
  out = {0.0f, 0.0f, 0.0f, 0.0f};
  for (int j = 0; j < 2; ++j) {
    const float* row = &texels[static_cast<size_t>(ys[j]) * width * 4];
    for (int i = 0; i < 2; ++i) {
      const float w = wx[i] * wy[j];
      const float* t = row + static_cast<size_t>(xs[i]) * 4;
      for (int c = 0; c < 4; ++c)
        out[c] += w * t[c];
    }
  }
  return out;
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
  for (const Vec3f& p : positions)
    Ensure(Finite(p), where + "a vertex position is not finite");
  for (const Triangle& t : triangles) {
    for (uint32_t v : t.v)
      Ensure(v < positions.size(), where + "a triangle index is out of range");
    Ensure(t.material >= 0 && t.material < static_cast<int>(materials.size()),
           where + "a triangle's material is out of range");
  }
  const auto check_ref = [&](const TextureRef& ref, const Material& m) {
    Ensure(ref.texture < static_cast<int>(textures.size()),
           where + "material '" + m.name + "' refers to a missing texture");
  };
  for (const Material& m : materials) {
    check_ref(m.base_color_texture, m);
    check_ref(m.metallic_roughness_texture, m);
    check_ref(m.emission_texture, m);
    Ensure(Finite(m.base_color) && Finite(m.emission) && std::isfinite(m.metallic) &&
               std::isfinite(m.roughness),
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
