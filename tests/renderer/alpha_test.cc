// Alpha modes (glTF alphaMode MASK and BLEND) and KHR_materials_transmission: rays, shadow rays
// and camera packets see through the holes of cutout materials.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/path_tracer.h"
#include "renderer/ray_caster.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

using scenes::Vec3f;
using testing::AddQuad;
using testing::Diffuse;

// A 4 x 4 m quad at z = 1 (texture u along +x) in material 1, optionally a wall at z = 2 in
// material 0. Material 1 masks by a 2 x 1 nearest texture: alpha 0 for x < 0, 1 for x > 0.
scenes::Scene MaskedQuad(bool wall, scenes::AlphaMode mode) {
  scenes::Scene s;
  s.name = "masked quad";
  s.materials = {Diffuse(0.5f, 1.0f), Diffuse(0.5f)};
  s.materials[1].alpha_mode = mode;
  if (mode == scenes::AlphaMode::kMask) {
    scenes::Texture t;
    t.name = "half";
    t.width = 2;
    t.height = 1;
    t.nearest = true;
    t.texels = {1, 1, 1, 0, 1, 1, 1, 1};
    s.textures.push_back(t);
    s.materials[1].base_color_texture.texture = 0;
  } else if (mode == scenes::AlphaMode::kBlend) {
    s.materials[1].alpha = 0.25f;
  }
  if (wall) AddQuad(&s, {-4, -4, 2}, {8, 0, 0}, {0, 8, 0}, 0);
  AddQuad(&s, {-2, -2, 1}, {4, 0, 0}, {0, 4, 0}, 1);
  const size_t first = s.uvs.size() - 4;
  s.uvs[first] = {0, 0};
  s.uvs[first + 1] = {1, 0};
  s.uvs[first + 2] = {1, 1};
  s.uvs[first + 3] = {0, 1};
  return s;
}

TEST(Alpha, MaskHolesLetRaysAndShadowRaysThrough) {
  const scenes::Scene s = MaskedQuad(false, scenes::AlphaMode::kMask);
  const RayCaster caster(s);
  const Vec3f hole = scenes::Normalize({-0.5f, 0.0f, 1.0f});
  const Vec3f solid = scenes::Normalize({0.5f, 0.0f, 1.0f});
  EXPECT_FALSE(caster.Intersect({0, 0, 0}, hole, 0.0f, 100.0f).hit);
  EXPECT_FALSE(caster.Occluded({0, 0, 0}, hole, 0.0f, 100.0f));
  const RayHit hit = caster.Intersect({0, 0, 0}, solid, 0.0f, 100.0f);
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.t * solid.z, 1.0f, 1e-5f);
  EXPECT_TRUE(caster.Occluded({0, 0, 0}, solid, 0.0f, 100.0f));
  // Collision queries treat the holes as solid.
  EXPECT_TRUE(caster.Intersect({0, 0, 0}, hole, 0.0f, 100.0f, true).hit);
}

TEST(Alpha, CameraSeesTheWallThroughTheMask) {
  const scenes::Scene s = MaskedQuad(true, scenes::AlphaMode::kMask);
  RenderOptions o;
  o.spp = 4;
  const PathTracer tracer(s, o);
  const RenderedFrame f =
      tracer.Render(testing::SmallCamera(32, 16, 16.0), Eigen::Isometry3d::Identity(), 0);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      // Planar depth of the pixel centre: the wall (2 m) left of centre, the quad (1 m) right.
      ASSERT_NEAR(f.depth_m.At(x, y), x < 16 ? 2.0f : 1.0f, 1e-5f) << x << "," << y;
      // Left: the emissive wall (radiance >= its emission 1). Right: the quad's camera side,
      // which faces nothing lit (the environment is black), so it is dark.
      if (x < 16) {
        ASSERT_GE(f.linear.At(x, y, 1), 1.0f) << x;
      } else {
        ASSERT_LT(f.linear.At(x, y, 1), 0.05f) << x;
      }
    }
}

TEST(Alpha, BlendIsPresentWithProbabilityAlpha) {
  const scenes::Scene s = MaskedQuad(false, scenes::AlphaMode::kBlend);
  const RayCaster caster(s);
  int hits = 0, occluded = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const float x = -0.9f + 1.8f * (i % 200) / 200.0f, y = -0.9f + 1.8f * (i / 200) / 100.0f;
    const Vec3f d = scenes::Normalize({x, y, 1.0f});
    hits += caster.Intersect({0, 0, 0}, d, 0.0f, 100.0f).hit;
    occluded += caster.Occluded({0, 0, 0}, d, 0.0f, 100.0f);
  }
  // Binomial(20000, 0.25): standard deviation 0.003.
  EXPECT_NEAR(hits / static_cast<double>(n), 0.25, 0.015);
  EXPECT_NEAR(occluded / static_cast<double>(n), 0.25, 0.015);
  // The same ray decides the same way (renders stay deterministic).
  const Vec3f d = scenes::Normalize({0.1f, 0.2f, 1.0f});
  const bool first = caster.Intersect({0, 0, 0}, d, 0.0f, 100.0f).hit;
  for (int i = 0; i < 10; ++i)
    ASSERT_EQ(caster.Intersect({0, 0, 0}, d, 0.0f, 100.0f).hit, first);
}

// KHR_materials_transmission as thin glass: rays pass with probability transmission.
TEST(Alpha, TransmissionLetsThatFractionThrough) {
  scenes::Scene s = MaskedQuad(false, scenes::AlphaMode::kOpaque);
  s.materials[1].transmission = 0.6f;
  const RayCaster caster(s);
  int hits = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const float x = -0.9f + 1.8f * (i % 200) / 200.0f, y = -0.9f + 1.8f * (i / 200) / 100.0f;
    hits += caster.Intersect({0, 0, 0}, scenes::Normalize({x, y, 1.0f}), 0.0f, 100.0f).hit;
  }
  EXPECT_NEAR(hits / static_cast<double>(n), 0.4, 0.015);
  EXPECT_FLOAT_EQ(Coverage(s, s.materials[1], {0.5f, 0.5f}), 0.4f);
  s.materials[1].transmission = 1.0f;
  const RayCaster clear(s);
  EXPECT_FALSE(clear.Intersect({0, 0, 0}, {0, 0, 1}, 0.0f, 100.0f).hit);
}

}  // namespace
}  // namespace codedvo::renderer
