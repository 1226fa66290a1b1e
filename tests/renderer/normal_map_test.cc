// Normal maps (glTF normalTexture): a Lambert quad under a directional light shades as the cosine
// between the light and the mapped normal, for tilts along the tangent and the bitangent.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/path_tracer.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

using scenes::Vec3f;

constexpr float kAlbedo = 0.6f, kIrradiance = 2.0f;

// A quad at z = 2 facing the camera (normal -z), texture u along +x and v along -y, tangent +x
// with the sign that makes the bitangent +y (-dP/dv), a 1 x 1 normal texture holding the
// tangent-space normal n_ts, and a directional light travelling along light_dir.
scenes::Scene NormalMappedQuad(Vec3f n_ts, Vec3f light_dir) {
  scenes::Scene s;
  s.name = "normal-mapped quad";
  s.materials = {testing::Diffuse(kAlbedo)};
  scenes::Texture t;
  t.name = "normal";
  t.width = t.height = 1;
  t.texels = {0.5f * (n_ts.x + 1), 0.5f * (n_ts.y + 1), 0.5f * (n_ts.z + 1), 1.0f};
  s.textures.push_back(t);
  s.materials[0].normal_texture.texture = 0;
  testing::AddQuad(&s, {-2, 2, 2}, {4, 0, 0}, {0, -4, 0}, 0);
  s.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  s.tangents.assign(4, {1, 0, 0});
  s.tangent_signs.assign(4, -1.0f);  // b = -(n x t) = -((0, 0, -1) x (1, 0, 0)) = +y.
  scenes::Light light;
  light.type = scenes::Light::Type::kDirectional;
  light.direction = scenes::Normalize(light_dir);
  light.intensity = {kIrradiance, kIrradiance, kIrradiance};
  s.lights.push_back(light);
  return s;
}

// Radiance of the image centre: with Lambert only, a delta light and nothing else to hit, one
// sample is exact: albedo / pi * E * cos(mapped normal, direction to the light).
float CentreRadiance(const scenes::Scene& s) {
  RenderOptions o;
  o.spp = 1;
  o.diffuse_only = true;
  const PathTracer tracer(s, o);
  const RenderedFrame f =
      tracer.Render(testing::SmallCamera(9, 9, 9.0), Eigen::Isometry3d::Identity(), 0);
  return f.linear.At(4, 4, 1);
}

TEST(NormalMap, FlatTexelKeepsTheNormal) {
  EXPECT_NEAR(CentreRadiance(NormalMappedQuad({0, 0, 1}, {0, 0, 1})), kAlbedo / M_PI * kIrradiance,
              1e-5);
}

// The tilts stay below 45 degrees: seen head on, a normal tilted further mirrors the view below
// the surface and is bent toward the face (renderer/shading_normal.h, tested there).
TEST(NormalMap, TiltAlongTheTangentScalesByItsCosine) {
  const float theta = 0.6981317f;  // 40 degrees.
  const Vec3f tilted = {std::sin(theta), 0.0f, std::cos(theta)};
  EXPECT_NEAR(CentreRadiance(NormalMappedQuad(tilted, {0, 0, 1})),
              std::cos(theta) * kAlbedo / M_PI * kIrradiance, 2e-3);
  // The light tilted the same way (towards +x as seen from the surface) lights it head on.
  const Vec3f toward = {-std::sin(theta), 0.0f, std::cos(theta)};  // Travels to -x, +z.
  EXPECT_NEAR(CentreRadiance(NormalMappedQuad(tilted, toward)), kAlbedo / M_PI * kIrradiance, 2e-3);
}

TEST(NormalMap, TiltAlongTheBitangentFollowsMinusV) {
  const float theta = 0.5235988f;                                 // 30 degrees.
  const Vec3f tilted = {0.0f, std::sin(theta), std::cos(theta)};  // Towards +y (bitangent).
  // A light travelling to -y arrives from +y: head on for the mapped normal.
  const Vec3f from_plus_y = {0.0f, -std::sin(theta), std::cos(theta)};
  const Vec3f from_minus_y = {0.0f, std::sin(theta), std::cos(theta)};
  EXPECT_NEAR(CentreRadiance(NormalMappedQuad(tilted, from_plus_y)), kAlbedo / M_PI * kIrradiance,
              2e-3);
  // From -y the light makes 2 theta = 60 degrees with the mapped normal: cos = 0.5.
  EXPECT_NEAR(CentreRadiance(NormalMappedQuad(tilted, from_minus_y)),
              0.5 * kAlbedo / M_PI * kIrradiance, 2e-3);
}

}  // namespace
}  // namespace codedvo::renderer
