// Procedural indoor scenes. Rooms are axis-aligned boxes (floor at y = 0, +Y up, metres) seen
// from inside; furniture is boxes. Textures are tileable value-noise fBm (Perlin 1985 style
// lattice noise) shaped into wood, tiles, plaster, wallpaper, fabric and posters.
#include "scenes/builtin_scenes.h"

#include <cmath>
#include <functional>

#include "core/error.h"
#include "scenes/gltf_loader.h"

namespace codedvo::scenes {
namespace {

constexpr float kPi = 3.14159265358979f;

uint64_t SplitMix(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) : state_(SplitMix(seed)) {}
  // Uniform in [0, 1).
  float Uniform() {
    state_ = SplitMix(state_);
    return static_cast<float>(state_ >> 40) / static_cast<float>(1ull << 24);
  }
  float Range(float lo, float hi) { return lo + (hi - lo) * Uniform(); }
  uint64_t Next() { return state_ = SplitMix(state_); }

 private:
  uint64_t state_;
};

// Lattice value in [0, 1) for integer cell (ix, iy) wrapped to period, seeded.
float Lattice(int ix, int iy, int period, uint64_t seed) {
  ix = ((ix % period) + period) % period;
  iy = ((iy % period) + period) % period;
  const uint64_t h = SplitMix(seed ^ SplitMix(static_cast<uint64_t>(ix) * 73856093u ^
                                              static_cast<uint64_t>(iy) * 19349663u));
  return static_cast<float>(h >> 40) / static_cast<float>(1ull << 24);
}

// Tileable value noise on [0, 1)^2 with `cells` lattice cells per side; smoothstep blend.
float ValueNoise(float u, float v, int cells, uint64_t seed) {
  const float x = u * cells, y = v * cells;
  const int ix = static_cast<int>(std::floor(x)), iy = static_cast<int>(std::floor(y));
  float fx = x - ix, fy = y - iy;
  fx = fx * fx * (3 - 2 * fx);
  fy = fy * fy * (3 - 2 * fy);
  const float a = Lattice(ix, iy, cells, seed), b = Lattice(ix + 1, iy, cells, seed);
  const float c = Lattice(ix, iy + 1, cells, seed), d = Lattice(ix + 1, iy + 1, cells, seed);
  return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
}

// Fractal sum of octaves, roughly in [0, 1].
float Fbm(float u, float v, int cells, int octaves, uint64_t seed) {
  float sum = 0, amp = 0.5f, norm = 0;
  for (int o = 0; o < octaves; ++o) {
    sum += amp * ValueNoise(u, v, cells << o, seed + o * 7919);
    norm += amp;
    amp *= 0.5f;
  }
  return sum / norm;
}

Texture MakeTexture(const std::string& name, int size,
                    const std::function<Vec3f(float u, float v)>& color) {
  Texture t;
  t.name = name;
  t.width = t.height = size;
  t.texels.resize(static_cast<size_t>(size) * size * 4);
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const Vec3f c = color((x + 0.5f) / size, (y + 0.5f) / size);
      float* p = &t.texels[(static_cast<size_t>(y) * size + x) * 4];
      p[0] = std::clamp(c.x, 0.0f, 1.0f);
      p[1] = std::clamp(c.y, 0.0f, 1.0f);
      p[2] = std::clamp(c.z, 0.0f, 1.0f);
      p[3] = 1.0f;
    }
  }
  return t;
}

Vec3f Lerp(Vec3f a, Vec3f b, float t) {
  return a * (1 - t) + b * t;
}

// Wood planks along u: 4 planks per tile, ring grain warped by noise, per-plank tint.
Texture Wood(uint64_t seed, Vec3f light, Vec3f dark) {
  return MakeTexture("wood", 256, [=](float u, float v) {
    const int plank = static_cast<int>(v * 4);
    const float tint = 0.8f + 0.4f * Lattice(plank, 0, 4, seed + 11);
    const float warp = Fbm(u, v, 4, 3, seed);
    const float grain = 0.5f + 0.5f * std::sin((v * 4 * 12 + warp * 8 + plank * 3.1f) * kPi);
    const float fine = Fbm(u, v, 32, 2, seed + 3);
    Vec3f c = Lerp(light, dark, 0.6f * grain + 0.4f * fine) * tint;
    const float edge = std::fmod(v * 4, 1.0f);
    if (edge < 0.03f || edge > 0.97f) c = c * 0.35f;
    const float joint = std::fmod(u * 2 + 0.5f * (plank % 2), 1.0f);
    if (joint < 0.01f) c = c * 0.4f;
    return c;
  });
}

// Square tiles (4 x 4 per texture) with grout and per-tile colour variation.
Texture Tiles(uint64_t seed, Vec3f base, Vec3f grout) {
  return MakeTexture("tiles", 256, [=](float u, float v) {
    const float x = u * 4, y = v * 4;
    const int ix = static_cast<int>(x), iy = static_cast<int>(y);
    const float fx = x - ix, fy = y - iy;
    if (fx < 0.04f || fy < 0.04f) return grout;
    const float var = 0.75f + 0.5f * Lattice(ix, iy, 4, seed);
    const float speck = Fbm(u, v, 16, 3, seed + 5);
    return base * (var * (0.8f + 0.4f * speck));
  });
}

// Plaster: near-uniform colour with low-contrast multi-scale noise (the low-texture case).
Texture Plaster(uint64_t seed, Vec3f base, float contrast) {
  return MakeTexture("plaster", 256, [=](float u, float v) {
    const float n = Fbm(u, v, 8, 5, seed);
    return base * (1.0f - contrast + 2.0f * contrast * n);
  });
}

// Wallpaper: stripes and a diamond motif over noise.
Texture Wallpaper(uint64_t seed, Vec3f a, Vec3f b) {
  return MakeTexture("wallpaper", 256, [=](float u, float v) {
    const float stripe = std::fmod(u * 8, 1.0f) < 0.5f ? 1.0f : 0.0f;
    const float du = std::fabs(std::fmod(u * 8, 1.0f) - 0.5f);
    const float dv = std::fabs(std::fmod(v * 8, 1.0f) - 0.5f);
    const float diamond = (du + dv) < 0.22f ? 1.0f : 0.0f;
    const float n = Fbm(u, v, 8, 3, seed);
    Vec3f c = Lerp(a, b, 0.25f * stripe + 0.6f * diamond);
    return c * (0.85f + 0.3f * n);
  });
}

// Fabric: fine weave plus blotchy noise.
Texture Fabric(uint64_t seed, Vec3f base) {
  return MakeTexture("fabric", 128, [=](float u, float v) {
    const float weave = 0.5f + 0.5f * std::sin(u * 64 * kPi) * std::sin(v * 64 * kPi);
    const float n = Fbm(u, v, 8, 4, seed);
    return base * (0.7f + 0.2f * weave + 0.3f * n);
  });
}

// Poster: random coloured discs and bars on a light background with a border.
Texture Poster(uint64_t seed) {
  Rng rng(seed);
  struct Shape {
    float x, y, r, w, h;
    Vec3f c;
    bool disc;
  };
  std::vector<Shape> shapes;
  for (int i = 0; i < 14; ++i)
    shapes.push_back({rng.Uniform(),
                      rng.Uniform(),
                      rng.Range(0.04f, 0.2f),
                      rng.Range(0.05f, 0.5f),
                      rng.Range(0.02f, 0.15f),
                      {rng.Range(0.05f, 0.9f), rng.Range(0.05f, 0.9f), rng.Range(0.05f, 0.9f)},
                      rng.Uniform() < 0.5f});
  const Vec3f paper = {rng.Range(0.6f, 0.85f), rng.Range(0.6f, 0.85f), rng.Range(0.55f, 0.8f)};
  Texture t = MakeTexture("poster", 256, [=](float u, float v) {
    if (u < 0.04f || u > 0.96f || v < 0.04f || v > 0.96f) return Vec3f{0.05f, 0.05f, 0.05f};
    Vec3f c = paper;
    for (const Shape& s : shapes) {
      const bool inside = s.disc ? (u - s.x) * (u - s.x) + (v - s.y) * (v - s.y) < s.r * s.r
                                 : std::fabs(u - s.x) < s.w / 2 && std::fabs(v - s.y) < s.h / 2;
      if (inside) c = s.c;
    }
    return c;
  });
  t.wrap_s = t.wrap_t = Wrap::kClamp;
  return t;
}

class Builder {
 public:
  explicit Builder(const std::string& name) { scene_.name = "builtin:" + name; }

  int AddTexture(Texture t) {
    scene_.textures.push_back(std::move(t));
    return static_cast<int>(scene_.textures.size()) - 1;
  }
  int AddMaterial(const std::string& name, Vec3f color, int texture = -1, float roughness = 0.8f,
                  float metallic = 0.0f) {
    Material m;
    m.name = name;
    m.base_color = color;
    m.base_color_texture.texture = texture;
    m.roughness = roughness;
    m.metallic = metallic;
    m.double_sided = true;
    scene_.materials.push_back(m);
    return static_cast<int>(scene_.materials.size()) - 1;
  }
  int AddEmitter(const std::string& name, Vec3f radiance) {
    Material m;
    m.name = name;
    m.base_color = {0.8f, 0.8f, 0.8f};
    m.metallic = 0.0f;
    m.emission = radiance;
    m.double_sided = false;
    scene_.materials.push_back(m);
    return static_cast<int>(scene_.materials.size()) - 1;
  }

  // Quad p0, p0 + u, p0 + u + v, p0 + v with normal u x v (front face). Texture coordinates
  // repeat every tile_m metres; v = 0 is the top edge (p0 + v), as images are stored top first.
  void Quad(Vec3f p0, Vec3f u, Vec3f v, int material, float tile_u, float tile_v) {
    const float lu = Length(u) / tile_u, lv = Length(v) / tile_v;
    const Vec3f n = Normalize(Cross(u, v));
    const uint32_t base = static_cast<uint32_t>(scene_.positions.size());
    const Vec3f corners[4] = {p0, p0 + u, p0 + u + v, p0 + v};
    const Vec2f uvs[4] = {{0, lv}, {lu, lv}, {lu, 0}, {0, 0}};
    for (int i = 0; i < 4; ++i) {
      scene_.positions.push_back(corners[i]);
      scene_.normals.push_back(n);
      scene_.uvs.push_back(uvs[i]);
    }
    scene_.triangles.push_back({{base, base + 1, base + 2}, material});
    scene_.triangles.push_back({{base, base + 2, base + 3}, material});
  }
  void Quad(Vec3f p0, Vec3f u, Vec3f v, int material, float tile_m = 1.0f) {
    Quad(p0, u, v, material, tile_m, tile_m);
  }

  // Box with centre c, half-extents h, rotated by yaw (radians) about +Y; outward faces.
  void Box(Vec3f c, Vec3f h, int material, float yaw = 0.0f, float tile_m = 0.5f) {
    const float cs = std::cos(yaw), sn = std::sin(yaw);
    const auto rot = [&](Vec3f a) { return Vec3f{cs * a.x + sn * a.z, a.y, -sn * a.x + cs * a.z}; };
    const Vec3f X = {2 * h.x, 0, 0}, Y = {0, 2 * h.y, 0}, Z = {0, 0, 2 * h.z};
    const auto face = [&](Vec3f p0, Vec3f u, Vec3f v) {
      Quad(c + rot(p0), rot(u), rot(v), material, tile_m);
    };
    face({h.x, -h.y, h.z}, -1.0f * Z, Y);   // +X
    face({-h.x, -h.y, -h.z}, Z, Y);         // -X
    face({-h.x, h.y, h.z}, X, -1.0f * Z);   // +Y
    face({-h.x, -h.y, -h.z}, X, Z);         // -Y
    face({-h.x, -h.y, h.z}, X, Y);          // +Z
    face({h.x, -h.y, -h.z}, -1.0f * X, Y);  // -Z
  }

  // Poster on a wall: a thin box whose front face shows the whole texture once.
  void Poster(Vec3f c, Vec3f h, int material, float yaw) { Box(c, h, material, yaw, 1.0f); }

  Scene Take() { return std::move(scene_); }

 private:
  Scene scene_;
};

struct Room {
  float x0, x1, z0, z1, height;
};

// Floor, ceiling and four walls facing inward. wall[0..3]: z0, z1, x0, x1.
void AddRoom(Builder& b, const Room& r, int floor, int ceiling, const int wall[4], float floor_tile,
             float wall_tile) {
  const float W = r.x1 - r.x0, D = r.z1 - r.z0, H = r.height;
  b.Quad({r.x0, 0, r.z1}, {W, 0, 0}, {0, 0, -D}, floor, floor_tile);
  b.Quad({r.x0, H, r.z0}, {W, 0, 0}, {0, 0, D}, ceiling, 1.5f);
  b.Quad({r.x0, 0, r.z0}, {W, 0, 0}, {0, H, 0}, wall[0], wall_tile);
  b.Quad({r.x1, 0, r.z1}, {-W, 0, 0}, {0, H, 0}, wall[1], wall_tile);
  b.Quad({r.x0, 0, r.z1}, {0, 0, -D}, {0, H, 0}, wall[2], wall_tile);
  b.Quad({r.x1, 0, r.z0}, {0, 0, D}, {0, H, 0}, wall[3], wall_tile);
}

// Ceiling light panel facing down, with radiance L.
void CeilingLight(Builder& b, int emitter, float x, float z, float size, float height) {
  b.Quad({x - size / 2, height - 0.005f, z - size / 2}, {size, 0, 0}, {0, 0, size}, emitter, size);
}

// Window on the wall z = z_wall facing -z (into a room at smaller z): glowing sky pane with a
// frame and a cross mullion.
void WindowOnZWall(Builder& b, int sky, int frame, float x, float y, float w, float h, float z) {
  b.Quad({x + w / 2, y, z - 0.004f}, {-w, 0, 0}, {0, h, 0}, sky, w);
  const float t = 0.05f, d = 0.06f;
  b.Box({x, y - t / 2, z - d / 2}, {w / 2 + t, t / 2, d / 2}, frame);
  b.Box({x, y + h + t / 2, z - d / 2}, {w / 2 + t, t / 2, d / 2}, frame);
  b.Box({x - w / 2 - t / 2, y + h / 2, z - d / 2}, {t / 2, h / 2, d / 2}, frame);
  b.Box({x + w / 2 + t / 2, y + h / 2, z - d / 2}, {t / 2, h / 2, d / 2}, frame);
  b.Box({x, y + h / 2, z - d / 2}, {0.02f, h / 2, d / 3}, frame);
  b.Box({x, y + h / 2, z - d / 2}, {w / 2, 0.02f, d / 3}, frame);
}

void Table(Builder& b, Vec3f top_center, Vec3f half, int top, int legs, float yaw = 0) {
  b.Box(top_center, half, top, yaw);
  const float leg = 0.03f, hy = (top_center.y - half.y) / 2;
  const float cs = std::cos(yaw), sn = std::sin(yaw);
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sz = -1; sz <= 1; sz += 2) {
      const float lx = sx * (half.x - 0.06f), lz = sz * (half.z - 0.06f);
      b.Box({top_center.x + cs * lx + sn * lz, hy, top_center.z - sn * lx + cs * lz},
            {leg, hy, leg}, legs, yaw);
    }
}

void Chair(Builder& b, float x, float z, float yaw, int seat, int legs) {
  const float cs = std::cos(yaw), sn = std::sin(yaw);
  const auto at = [&](float lx, float y, float lz) {
    return Vec3f{x + cs * lx + sn * lz, y, z - sn * lx + cs * lz};
  };
  b.Box(at(0, 0.45f, 0), {0.22f, 0.025f, 0.22f}, seat, yaw);
  for (int sx = -1; sx <= 1; sx += 2)
    for (int sz = -1; sz <= 1; sz += 2)
      b.Box(at(sx * 0.19f, 0.215f, sz * 0.19f), {0.02f, 0.215f, 0.02f}, legs, yaw);
  b.Box(at(0, 0.72f, -0.2f), {0.22f, 0.25f, 0.02f}, seat, yaw);
}

// Shelf unit against a wall: sides, boards and rows of books in random colours.
void Shelf(Builder& b, Rng& rng, Vec3f base, float width, float height, float depth, float yaw,
           int wood, const std::vector<int>& books) {
  const float cs = std::cos(yaw), sn = std::sin(yaw);
  const auto at = [&](float lx, float y, float lz) {
    return Vec3f{base.x + cs * lx + sn * lz, y, base.z - sn * lx + cs * lz};
  };
  b.Box(at(-width / 2, height / 2, 0), {0.015f, height / 2, depth / 2}, wood, yaw);
  b.Box(at(width / 2, height / 2, 0), {0.015f, height / 2, depth / 2}, wood, yaw);
  const int boards = 5;
  for (int i = 0; i < boards; ++i) {
    const float y = 0.05f + i * (height - 0.1f) / (boards - 1);
    b.Box(at(0, y, 0), {width / 2, 0.012f, depth / 2}, wood, yaw);
    if (i == boards - 1) break;
    float lx = -width / 2 + 0.03f;
    while (lx < width / 2 - 0.08f) {
      const float w = rng.Range(0.02f, 0.05f), h = rng.Range(0.15f, 0.28f);
      const int mat = books[rng.Next() % books.size()];
      if (rng.Uniform() < 0.85f)
        b.Box(at(lx + w / 2, y + 0.012f + h / 2, 0), {w / 2, h / 2, depth / 2.5f}, mat, yaw);
      lx += w + 0.004f;
    }
  }
}

std::vector<int> BookMaterials(Builder& b, Rng& rng) {
  std::vector<int> out;
  for (int i = 0; i < 8; ++i)
    out.push_back(b.AddMaterial(
        "book", {rng.Range(0.05f, 0.7f), rng.Range(0.05f, 0.6f), rng.Range(0.05f, 0.6f)}, -1,
        0.6f));
  return out;
}

// Potted plant: a pot and a crown of leaf boxes at random yaws and heights.
void Plant(Builder& b, Rng& rng, Vec3f base, float height, int pot, int leaves) {
  const float r = 0.12f + 0.05f * rng.Uniform();
  b.Box({base.x, 0.2f, base.z}, {r, 0.2f, r}, pot);
  for (int i = 0; i < 5; ++i) {
    const float y = 0.45f + (height - 0.55f) * (i + rng.Uniform()) / 5;
    // One draw per statement: the order of evaluation of function arguments is unspecified.
    const float w = 0.12f + 0.14f * rng.Uniform();
    const float dx = rng.Range(-0.08f, 0.08f), dz = rng.Range(-0.08f, 0.08f);
    const float depth = 0.03f + 0.05f * rng.Uniform();
    const float yaw = rng.Range(0.0f, kPi);
    b.Box({base.x + dx, y, base.z + dz}, {w, 0.1f, depth}, leaves, yaw, 0.3f);
  }
}

// Floor lamp: base plate, pole and a shade (not emissive).
void FloorLamp(Builder& b, Vec3f base, int metal, int shade) {
  b.Box({base.x, 0.015f, base.z}, {0.16f, 0.015f, 0.16f}, metal);
  b.Box({base.x, 0.8f, base.z}, {0.015f, 0.78f, 0.015f}, metal);
  b.Box({base.x, 1.62f, base.z}, {0.2f, 0.14f, 0.2f}, shade, 0.3f);
}

// Armchair centred at (x, z) facing local +z rotated by yaw: seat, back and two arms.
void Armchair(Builder& b, float x, float z, float yaw, int fabric) {
  const float cs = std::cos(yaw), sn = std::sin(yaw);
  const auto at = [&](float lx, float y, float lz) {
    return Vec3f{x + cs * lx + sn * lz, y, z - sn * lx + cs * lz};
  };
  b.Box(at(0, 0.22f, 0.05f), {0.38f, 0.22f, 0.36f}, fabric, yaw);
  b.Box(at(0, 0.6f, -0.33f), {0.38f, 0.22f, 0.09f}, fabric, yaw);
  b.Box(at(-0.42f, 0.33f, 0.0f), {0.08f, 0.33f, 0.42f}, fabric, yaw);
  b.Box(at(0.42f, 0.33f, 0.0f), {0.08f, 0.33f, 0.42f}, fabric, yaw);
}

// Low cabinet (half-extents half before the yaw) with things on it: a vase (things[0]) and a
// stack of three books (random others of things).
void Cabinet(Builder& b, Rng& rng, Vec3f base, Vec3f half, float yaw, int wood,
             const std::vector<int>& things) {
  const float cs = std::cos(yaw), sn = std::sin(yaw);
  const auto at = [&](float lx, float y) { return Vec3f{base.x + cs * lx, y, base.z - sn * lx}; };
  b.Box({base.x, half.y, base.z}, half, wood, yaw);
  const float top = 2 * half.y;
  b.Box(at(-0.5f * half.x, top + 0.13f), {0.06f, 0.13f, 0.06f}, things[0], yaw);
  for (int i = 0; i < 3; ++i) {
    const int book = things[1 + rng.Next() % (things.size() - 1)];
    const float turn = rng.Range(-0.3f, 0.3f);
    b.Box(at(0.4f * half.x, top + 0.02f + 0.04f * i), {0.14f - 0.015f * i, 0.02f, 0.1f}, book,
          yaw + turn);
  }
}

// The living room's free corners (drawn after the rest, which they leave in place): an
// armchair and a side table with a lamp, a floor lamp, a cabinet and a second plant.
void LivingRoomCorners(Builder& b, Rng& rng, int fabric, int wood, int metal, int pot, int plant,
                       const std::vector<int>& books) {
  const float chair_x = rng.Range(1.6f, 1.8f), chair_z = rng.Range(1.3f, 1.5f);
  Armchair(b, chair_x, chair_z, kPi + rng.Range(0.55f, 0.75f), fabric);
  Table(b, {2.55f, 0.55f, 2.1f}, {0.22f, 0.02f, 0.22f}, wood, metal);
  const int shade = b.AddMaterial("lamp_shade", {0.85f, 0.8f, 0.65f}, -1, 0.9f);
  b.Box({2.55f, 0.68f, 2.1f}, {0.05f, 0.1f, 0.05f}, metal);
  b.Box({2.55f, 0.86f, 2.1f}, {0.13f, 0.09f, 0.13f}, shade, 0.2f);
  FloorLamp(b, {rng.Range(-2.6f, -2.4f), 0.0f, -2.2f}, metal, shade);
  const float cabinet_x = rng.Range(-1.5f, -1.3f);
  Cabinet(b, rng, {cabinet_x, 0.0f, 2.26f}, {0.5f, 0.32f, 0.2f}, 0.0f, wood,
          {pot, books[0], books[1], books[2]});
  Plant(b, rng, {2.55f, 0.0f, -2.15f}, 1.3f, pot, plant);
}

Scene LivingRoom(uint64_t seed) {
  Rng rng(seed);
  Builder b("livingroom");
  const Room r{-3.0f, 3.0f, -2.5f, 2.5f, 2.7f};
  const int floor = b.AddMaterial(
      "floor_wood", {1, 1, 1},
      b.AddTexture(Wood(rng.Next(), {0.55f, 0.36f, 0.2f}, {0.3f, 0.17f, 0.08f})), 0.5f);
  const int paper =
      b.AddMaterial("wallpaper", {1, 1, 1},
                    b.AddTexture(Wallpaper(rng.Next(), {0.7f, 0.62f, 0.5f}, {0.45f, 0.3f, 0.3f})));
  const int plaster = b.AddMaterial("plaster", {1, 1, 1},
                                    b.AddTexture(Plaster(rng.Next(), {0.75f, 0.74f, 0.7f}, 0.12f)));
  const int ceiling = b.AddMaterial("ceiling", {1, 1, 1},
                                    b.AddTexture(Plaster(rng.Next(), {0.8f, 0.8f, 0.78f}, 0.06f)));
  const int fabric = b.AddMaterial("sofa_fabric", {1, 1, 1},
                                   b.AddTexture(Fabric(rng.Next(), {0.25f, 0.32f, 0.45f})), 0.95f);
  const int table_wood = b.AddMaterial(
      "table_wood", {1, 1, 1},
      b.AddTexture(Wood(rng.Next(), {0.6f, 0.45f, 0.3f}, {0.35f, 0.22f, 0.12f})), 0.35f);
  const int metal = b.AddMaterial("metal", {0.8f, 0.8f, 0.82f}, -1, 0.3f, 1.0f);
  const int rug = b.AddMaterial(
      "rug", {1, 1, 1},
      b.AddTexture(Wallpaper(rng.Next(), {0.5f, 0.15f, 0.12f}, {0.8f, 0.7f, 0.4f})), 0.95f);
  const int light = b.AddEmitter("ceiling_light", {9.0f, 8.6f, 7.8f});
  const int sky = b.AddEmitter("window_sky", {3.0f, 3.4f, 4.0f});
  const int frame = b.AddMaterial("window_frame", {0.85f, 0.85f, 0.83f}, -1, 0.5f);
  const int walls[4] = {paper, plaster, plaster, paper};
  AddRoom(b, r, floor, ceiling, walls, 2.0f, 1.0f);
  CeilingLight(b, light, -1.2f, 0.0f, 0.7f, r.height);
  CeilingLight(b, light, 1.3f, 0.2f, 0.7f, r.height);
  WindowOnZWall(b, sky, frame, rng.Range(-0.5f, 0.5f), 0.9f, 1.6f, 1.2f, r.z1);
  // Sofa against the z0 wall.
  const float sx = rng.Range(-0.6f, 0.6f);
  b.Box({sx, 0.22f, -2.05f}, {1.0f, 0.22f, 0.42f}, fabric);
  b.Box({sx, 0.62f, -2.38f}, {1.0f, 0.2f, 0.1f}, fabric);
  b.Box({sx - 1.0f, 0.32f, -2.05f}, {0.1f, 0.32f, 0.42f}, fabric);
  b.Box({sx + 1.0f, 0.32f, -2.05f}, {0.1f, 0.32f, 0.42f}, fabric);
  b.Box({sx - 0.45f, 0.52f, -2.2f}, {0.2f, 0.12f, 0.08f}, rug, 0.1f);  // Cushion.
  // Rug and coffee table.
  b.Box({sx, 0.006f, -0.9f}, {1.1f, 0.006f, 0.75f}, rug, 0.0f, 1.2f);
  Table(b, {sx + rng.Range(-0.2f, 0.2f), 0.42f, -0.9f}, {0.55f, 0.025f, 0.3f}, table_wood, metal,
        rng.Range(-0.15f, 0.15f));
  // Shelf on the x0 wall, books.
  const std::vector<int> books = BookMaterials(b, rng);
  Shelf(b, rng, {-2.8f, 0.0f, rng.Range(-0.8f, 0.4f)}, 1.4f, 1.9f, 0.32f, kPi / 2, table_wood,
        books);
  // TV bench and screen on the x1 wall.
  b.Box({2.75f, 0.25f, 0.0f}, {0.22f, 0.25f, 0.8f}, table_wood);
  b.Box({2.9f, 1.2f, 0.0f}, {0.03f, 0.35f, 0.6f},
        b.AddMaterial("screen", {0.02f, 0.02f, 0.025f}, -1, 0.15f));
  // Posters.
  for (int i = 0; i < 3; ++i) {
    const int mat = b.AddMaterial("poster", {1, 1, 1}, b.AddTexture(Poster(rng.Next())), 0.6f);
    if (i < 2)
      b.Poster({-1.8f + 1.2f * i + rng.Range(-0.2f, 0.2f), 1.65f, -2.49f}, {0.3f, 0.4f, 0.01f}, mat,
               0);
    else
      b.Poster({2.98f, 1.6f, rng.Range(1.2f, 1.8f)}, {0.35f, 0.3f, 0.01f}, mat, -kPi / 2);
  }
  // Plant pot.
  const int pot = b.AddMaterial("pot", {0.6f, 0.3f, 0.2f}, -1, 0.7f);
  b.Box({-2.5f, 0.25f, 2.1f}, {0.18f, 0.25f, 0.18f}, pot);
  const int plant = b.AddMaterial("plant", {1, 1, 1},
                                  b.AddTexture(Fabric(rng.Next(), {0.15f, 0.4f, 0.12f})), 0.9f);
  b.Box({-2.5f, 0.85f, 2.1f}, {0.3f, 0.35f, 0.3f}, plant, 0.4f);
  LivingRoomCorners(b, rng, fabric, table_wood, metal, pot, plant, books);
  return b.Take();
}

// The dining room's free corners (drawn after the rest, which they leave in place): two
// plants and a cabinet on the x0 wall.
void DiningRoomCorners(Builder& b, Rng& rng, int wood, int vase, const std::vector<int>& books) {
  const int pot = b.AddMaterial("pot", {0.55f, 0.32f, 0.22f}, -1, 0.7f);
  const int leaves = b.AddMaterial("plant", {1, 1, 1},
                                   b.AddTexture(Fabric(rng.Next(), {0.18f, 0.42f, 0.14f})), 0.9f);
  Plant(b, rng, {-2.1f, 0.0f, -1.85f}, 1.3f, pot, leaves);
  Plant(b, rng, {2.1f, 0.0f, 1.85f}, 1.1f, pot, leaves);
  const float cabinet_z = rng.Range(1.1f, 1.4f);
  Cabinet(b, rng, {-2.28f, 0.0f, cabinet_z}, {0.5f, 0.4f, 0.2f}, kPi / 2, wood,
          {vase, books[3], books[4], books[5]});
}

Scene DiningRoom(uint64_t seed) {
  Rng rng(seed);
  Builder b("diningroom");
  const Room r{-2.5f, 2.5f, -2.25f, 2.25f, 2.7f};
  const int floor =
      b.AddMaterial("floor_tiles", {1, 1, 1},
                    b.AddTexture(Tiles(rng.Next(), {0.6f, 0.55f, 0.5f}, {0.2f, 0.2f, 0.2f})), 0.4f);
  const int paper = b.AddMaterial(
      "wallpaper", {1, 1, 1},
      b.AddTexture(Wallpaper(rng.Next(), {0.55f, 0.65f, 0.55f}, {0.25f, 0.35f, 0.3f})));
  const int plaster = b.AddMaterial(
      "plaster", {1, 1, 1}, b.AddTexture(Plaster(rng.Next(), {0.78f, 0.72f, 0.62f}, 0.12f)));
  const int ceiling = b.AddMaterial("ceiling", {1, 1, 1},
                                    b.AddTexture(Plaster(rng.Next(), {0.8f, 0.8f, 0.78f}, 0.06f)));
  const int wood = b.AddMaterial(
      "table_wood", {1, 1, 1},
      b.AddTexture(Wood(rng.Next(), {0.5f, 0.32f, 0.18f}, {0.25f, 0.14f, 0.07f})), 0.4f);
  const int seat = b.AddMaterial("chair_fabric", {1, 1, 1},
                                 b.AddTexture(Fabric(rng.Next(), {0.5f, 0.2f, 0.15f})), 0.9f);
  const int light = b.AddEmitter("ceiling_light", {9.0f, 8.6f, 7.8f});
  const int sky = b.AddEmitter("window_sky", {3.0f, 3.4f, 4.0f});
  const int frame = b.AddMaterial("window_frame", {0.85f, 0.85f, 0.83f}, -1, 0.5f);
  const int walls[4] = {paper, plaster, paper, plaster};
  AddRoom(b, r, floor, ceiling, walls, 1.2f, 1.0f);
  CeilingLight(b, light, 0.0f, 0.0f, 0.8f, r.height);
  CeilingLight(b, light, -1.6f, -1.2f, 0.5f, r.height);
  WindowOnZWall(b, sky, frame, rng.Range(-0.8f, 0.8f), 0.9f, 1.4f, 1.2f, r.z1);
  const float tx = rng.Range(-0.3f, 0.3f), tz = rng.Range(-0.3f, 0.1f);
  Table(b, {tx, 0.74f, tz}, {0.9f, 0.03f, 0.45f}, wood, wood);
  for (int i = 0; i < 3; ++i) {
    const float x = tx - 0.55f + 0.55f * i;
    Chair(b, x, tz - 0.75f + rng.Range(-0.05f, 0.05f), rng.Range(-0.2f, 0.2f), seat, wood);
    Chair(b, x, tz + 0.75f, kPi + rng.Range(-0.2f, 0.2f), seat, wood);
  }
  // Sideboard with items and a shelf.
  b.Box({0.0f, 0.42f, -2.0f}, {0.9f, 0.42f, 0.22f}, wood);
  const int vase = b.AddMaterial("vase", {0.2f, 0.35f, 0.6f}, -1, 0.2f);
  b.Box({-0.5f, 0.96f, -2.0f}, {0.07f, 0.12f, 0.07f}, vase);
  b.Box({0.4f, 0.9f, -2.0f}, {0.15f, 0.06f, 0.1f},
        b.AddMaterial("bowl", {0.85f, 0.8f, 0.7f}, -1, 0.3f));
  const std::vector<int> books = BookMaterials(b, rng);
  Shelf(b, rng, {2.3f, 0.0f, rng.Range(-1.0f, 0.5f)}, 1.2f, 1.8f, 0.3f, -kPi / 2, wood, books);
  for (int i = 0; i < 3; ++i) {
    const int mat = b.AddMaterial("poster", {1, 1, 1}, b.AddTexture(Poster(rng.Next())), 0.6f);
    if (i < 2)
      b.Poster({-1.0f + 2.0f * i, 1.7f, -2.24f}, {0.3f, 0.4f, 0.01f}, mat, 0);
    else
      b.Poster({-2.49f, 1.6f, rng.Range(-0.5f, 0.5f)}, {0.45f, 0.35f, 0.01f}, mat, kPi / 2);
  }
  DiningRoomCorners(b, rng, wood, vase, books);
  return b.Take();
}

Scene Corridor(uint64_t seed) {
  Rng rng(seed);
  Builder b("corridor");
  const Room r{-1.0f, 1.0f, -10.0f, 10.0f, 2.6f};
  const int floor = b.AddMaterial(
      "floor_tiles", {1, 1, 1},
      b.AddTexture(Tiles(rng.Next(), {0.45f, 0.45f, 0.47f}, {0.25f, 0.25f, 0.25f})), 0.4f);
  const int plaster = b.AddMaterial(
      "plaster", {1, 1, 1}, b.AddTexture(Plaster(rng.Next(), {0.72f, 0.72f, 0.68f}, 0.05f)));
  const int ceiling = b.AddMaterial("ceiling", {1, 1, 1},
                                    b.AddTexture(Plaster(rng.Next(), {0.8f, 0.8f, 0.8f}, 0.04f)));
  const int door =
      b.AddMaterial("door_wood", {1, 1, 1},
                    b.AddTexture(Wood(rng.Next(), {0.5f, 0.35f, 0.22f}, {0.3f, 0.2f, 0.1f})), 0.5f);
  const int skirting = b.AddMaterial("skirting", {0.2f, 0.2f, 0.2f}, -1, 0.5f);
  const int light = b.AddEmitter("ceiling_light", {8.0f, 8.0f, 7.6f});
  const int sky = b.AddEmitter("window_sky", {3.0f, 3.4f, 4.0f});
  const int frame = b.AddMaterial("window_frame", {0.85f, 0.85f, 0.83f}, -1, 0.5f);
  const int walls[4] = {plaster, plaster, plaster, plaster};
  AddRoom(b, r, floor, ceiling, walls, 0.8f, 1.5f);
  for (float z = -8.75f; z < 10.0f; z += 2.5f)
    CeilingLight(b, light, 0.0f, z, 0.5f, r.height);
  WindowOnZWall(b, sky, frame, 0.0f, 0.9f, 1.2f, 1.3f, r.z1);
  b.Box({-0.99f, 0.05f, 0.0f}, {0.01f, 0.05f, 10.0f}, skirting);
  b.Box({0.99f, 0.05f, 0.0f}, {0.01f, 0.05f, 10.0f}, skirting);
  for (float z = -8.0f; z < 9.0f; z += 4.0f) {
    const float jitter = rng.Range(-0.4f, 0.4f);
    b.Box({-0.985f, 1.05f, z + jitter}, {0.02f, 1.05f, 0.45f}, door);
    b.Box({0.985f, 1.05f, z + 2.0f - jitter}, {0.02f, 1.05f, 0.45f}, door);
  }
  for (int i = 0; i < 4; ++i) {
    const int mat = b.AddMaterial("poster", {1, 1, 1}, b.AddTexture(Poster(rng.Next())), 0.6f);
    const bool left = i % 2 == 0;
    b.Poster({left ? -0.985f : 0.985f, 1.55f, -7.0f + 4.5f * i + rng.Range(-0.3f, 0.3f)},
             {0.3f, 0.4f, 0.01f}, mat, left ? kPi / 2 : -kPi / 2);
  }
  return b.Take();
}

}  // namespace

std::vector<std::string> BuiltinSceneNames() {
  return {"livingroom", "diningroom", "corridor"};
}

Scene MakeBuiltinScene(const std::string& name, uint64_t seed) {
  Scene scene;
  if (name == "livingroom")
    scene = LivingRoom(seed);
  else if (name == "diningroom")
    scene = DiningRoom(seed);
  else if (name == "corridor")
    scene = Corridor(seed);
  else
    throw Error("unknown scene 'builtin:" + name +
                "' (builtin scenes: builtin:livingroom, builtin:diningroom, builtin:corridor)");
  scene.Check();
  return scene;
}

Scene LoadSceneSource(const std::string& source, const SceneSourceOptions& options) {
  const std::string prefix = "builtin:";
  if (source.compare(0, prefix.size(), prefix) == 0)
    return MakeBuiltinScene(source.substr(prefix.size()), options.seed);
  GltfLoadOptions gltf;
  gltf.scale = options.scale;
  return LoadGltfScene(source, gltf);
}

}  // namespace codedvo::scenes
