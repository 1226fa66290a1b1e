// Shading normals bent as Cycles does (renderer/shading_normal.h): the bent normal against an
// independent numerical root, and a Lambert floor with vertex normals tilted 55 degrees against
// its expected radiance under a uniform sky.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/path_tracer.h"
#include "renderer/shading_normal.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

using scenes::Dot;
using scenes::Vec3f;

constexpr float kTilt = 55.0f * 3.14159265f / 180.0f;
const Vec3f kUp = {0, 1, 0};
const Vec3f kTilted = {0, std::cos(kTilt), std::sin(kTilt)};  // 55 degrees from +y toward +z.

// The threshold of shading_normal.h.
float Threshold(Vec3f i) {
  return std::fmin(0.9f * Dot(kUp, i), 0.01f);
}

// R.ng - t for the normal cos(theta) up + sin(theta) z, the view i.
double Lift(double theta, Vec3f i) {
  const double c = std::cos(theta), s = std::sin(theta);
  const double n_dot_i = c * i.y + s * i.z;
  return 2 * n_dot_i * c - i.y - Threshold(i);
}

// The angle from +y of the valid normal nearest kTilted, by bisection on Lift.
double BentAngle(Vec3f i) {
  double lo = 0, hi = kTilt;  // Lift(lo) > 0 > Lift(hi).
  for (int k = 0; k < 60; ++k) {
    const double mid = 0.5 * (lo + hi);
    (Lift(mid, i) > 0 ? lo : hi) = mid;
  }
  return lo;
}

TEST(ShadingNormal, ValidNormalsStayAndInvalidOnesBendToTheThreshold) {
  const Vec3f toward = scenes::Normalize({0, 1, 1});  // Viewer on the side N leans to.
  EXPECT_EQ(EnsureValidReflection(kUp, toward, kTilted).z, kTilted.z);
  const Vec3f away = scenes::Normalize({0, 1, -1});  // Viewer behind N: its reflection is below.
  const Vec3f bent = EnsureValidReflection(kUp, away, kTilted);
  const Vec3f r = bent * (2 * Dot(bent, away)) - away;
  EXPECT_NEAR(Dot(kUp, r), Threshold(away), 1e-4);
  EXPECT_NEAR(bent.x, 0.0f, 1e-6);  // In the plane of N and Ng.
  EXPECT_NEAR(Dot(bent, bent), 1.0f, 1e-5);
  EXPECT_NEAR(std::acos(bent.y), BentAngle(away), 1e-3);  // The root nearest N.
  EXPECT_GT(bent.z, 0.0f);                                // Still leaning the way N leans.
}

// Radiance of a Lambert floor (albedo rho, vertex normals kTilted) under a sky of radiance 1,
// seen along the camera's forward axis looking down 45 degrees toward +z (sign +1) or -z (-1).
float FloorRadiance(float rho, float sign) {
  scenes::Scene s;
  s.name = "tilted floor";
  s.materials.push_back(testing::Diffuse(rho));
  testing::AddQuad(&s, {100, 0, -100}, {-200, 0, 0}, {0, 0, 200}, 0);  // Faces +y.
  for (Vec3f& n : s.normals)
    n = kTilted;
  RenderOptions o;
  o.spp = 16384;
  o.max_bounces = 1;
  o.diffuse_only = true;
  o.environment = {1, 1, 1};
  o.threads = 2;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d forward = Eigen::Vector3d(0, -1, sign).normalized();
  const Eigen::Vector3d right(-sign, 0, 0);
  pose.linear().col(0) = right;
  pose.linear().col(1) = forward.cross(right);
  pose.linear().col(2) = forward;
  pose.translation() = Eigen::Vector3d(0, 1, 0);
  return PathTracer(s, o).Render(testing::SmallCamera(1, 1, 1000.0), pose, 0).linear.pixels[1];
}

// Cosine-weighted directions around a normal tilted gamma from the surface's are above it with
// probability (1 + cos gamma) / 2, so the floor reflects rho (1 + cos gamma) / 2.
TEST(ShadingNormal, TiltedVertexNormalsGiveTheExpectedLambertRadiance) {
  const float rho = 0.5f;
  // Viewed from the side the normals lean to: N is valid, gamma = 55 degrees.
  EXPECT_NEAR(FloorRadiance(rho, -1), rho * (1 + std::cos(kTilt)) / 2, 0.005);
  // Viewed from behind them: N is bent to BentAngle (falling back to Ng gave rho).
  const double gamma = BentAngle(scenes::Normalize({0, 1, -1}));
  EXPECT_NEAR(FloorRadiance(rho, 1), rho * (1 + std::cos(gamma)) / 2, 0.005) << gamma;
}

}  // namespace
}  // namespace codedvo::renderer
