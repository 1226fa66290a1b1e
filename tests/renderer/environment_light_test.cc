// Next-event estimation of the environment (renderer/integrator.cc, SampleEnvironment): a Lambert
// floor under a roof with a square skylight, lit by the sky alone (direct light only). Its
// radiance is rho F with F the skylight's form factor, and with the sky sampled by both BSDF and
// next-event rays (MIS) each sample's variance is half of BSDF sampling's alone.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/path_tracer.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

constexpr float kRho = 0.5f;
constexpr double kPi = 3.14159265358979;

// Floor y = 0 (faces +y), roof y = 1 with a 1 m square hole centred above the origin.
scenes::Scene SkylightRoom() {
  scenes::Scene s;
  s.name = "skylight";
  s.materials.push_back(testing::Diffuse(kRho));
  s.materials.push_back(testing::Diffuse(0.0f));
  testing::AddQuad(&s, {100, 0, -100}, {-200, 0, 0}, {0, 0, 200}, 0);
  testing::AddQuad(&s, {-100, 1, 0.5f}, {200, 0, 0}, {0, 0, 99.5f}, 1);
  testing::AddQuad(&s, {-100, 1, -100}, {200, 0, 0}, {0, 0, 99.5f}, 1);
  testing::AddQuad(&s, {0.5f, 1, -0.5f}, {99.5f, 0, 0}, {0, 0, 1}, 1);
  testing::AddQuad(&s, {-100, 1, -0.5f}, {99.5f, 0, 0}, {0, 0, 1}, 1);
  return s;
}

// Form factor from a point to a parallel a x b rectangle at height h with a corner above it
// (Howell's catalogue, configuration B-3).
double CornerFormFactor(double a, double b, double h) {
  const double x = a / h, y = b / h;
  return (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
         (2 * kPi);
}

// A 16 x 16 view of the floor around the origin, from 0.5 m above it (0.5 mm per pixel).
RenderedFrame RenderFloor(int spp, int frame) {
  const scenes::Scene scene = SkylightRoom();
  RenderOptions o;
  o.spp = spp;
  o.max_bounces = 1;
  o.diffuse_only = true;
  o.environment = {1, 1, 1};
  o.threads = 2;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = Eigen::Vector3d(1, 0, 0);
  pose.linear().col(1) = Eigen::Vector3d(0, 0, 1);
  pose.linear().col(2) = Eigen::Vector3d(0, -1, 0);
  pose.translation() = Eigen::Vector3d(0, 0.5, 0);
  return PathTracer(scene, o).Render(testing::SmallCamera(16, 16, 1000.0), pose, frame);
}

TEST(EnvironmentLight, SkylitFloorHasTheFormFactorRadiance) {
  const double f = 4 * CornerFormFactor(0.5, 0.5, 1.0);
  ASSERT_NEAR(f, 0.2394, 1e-4);
  const RenderedFrame frame = RenderFloor(1024, 0);
  double mean = 0;
  for (float v : frame.linear.pixels)
    mean += v;
  mean /= frame.linear.pixels.size();
  EXPECT_NEAR(mean, kRho * f, 0.002 * kRho * f);
}

// BSDF sampling alone: each sample is rho V with V ~ Bernoulli(F), variance rho^2 F (1 - F).
// With the environment's cosine-weighted next-event ray as well (the same density as the
// Lambert BSDF's, so the power heuristic gives each 1/2) a sample is rho (V1 + V2) / 2: half.
TEST(EnvironmentLight, NextEventRaysHalveTheVarianceOfSkyLight) {
  const double f = 4 * CornerFormFactor(0.5, 0.5, 1.0);
  double sum = 0, sum_sq = 0;
  int n = 0;
  for (int frame = 0; frame < 4; ++frame) {
    const RenderedFrame r = RenderFloor(1, frame);
    for (size_t p = 0; p < r.linear.pixels.size(); p += 3) {
      const double v = r.linear.pixels[p];
      sum += v;
      sum_sq += v * v;
      ++n;
    }
  }
  const double mean = sum / n, variance = (sum_sq - n * mean * mean) / (n - 1);
  const double bsdf_only = kRho * kRho * f * (1 - f);
  EXPECT_NEAR(variance / bsdf_only, 0.5, 0.08) << "mean " << mean;
}

}  // namespace
}  // namespace codedvo::renderer
