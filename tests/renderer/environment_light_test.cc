// Next-event estimation of the environment (renderer/integrator.cc, SampleEnvironment, and
// renderer/sky_guide.h): a Lambert floor under a roof with a square skylight, lit by the sky
// alone (direct light only). Its radiance is rho F with F the skylight's form factor, with the
// sky guide and without. Cosine-weighted next-event rays (MIS) halve each sample's variance
// against BSDF sampling alone; the guide's rays go through the skylight and cut it far more.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/path_tracer.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

constexpr float kRho = 0.5f;
constexpr double kPi = 3.14159265358979;

// Form factor from a point to a parallel a x b rectangle at height h with a corner above it
// (Howell's catalogue, configuration B-3).
double CornerFormFactor(double a, double b, double h) {
  const double x = a / h, y = b / h;
  return (x / std::sqrt(1 + x * x) * std::atan(y / std::sqrt(1 + x * x)) +
          y / std::sqrt(1 + y * y) * std::atan(x / std::sqrt(1 + y * y))) /
         (2 * kPi);
}

// A 16 x 16 view of the floor around the origin, from 0.5 m above it (0.5 mm per pixel).
RenderedFrame RenderFloor(int spp, int frame, bool guided) {
  const scenes::Scene scene = testing::SkylightRoom(kRho);
  RenderOptions o;
  o.spp = spp;
  o.max_bounces = 1;
  o.diffuse_only = true;
  o.environment = {1, 1, 1};
  o.cosine_sky_rays = !guided;
  o.threads = 2;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear().col(0) = Eigen::Vector3d(1, 0, 0);
  pose.linear().col(1) = Eigen::Vector3d(0, 0, 1);
  pose.linear().col(2) = Eigen::Vector3d(0, -1, 0);
  pose.translation() = Eigen::Vector3d(0, 0.5, 0);
  const PathTracer tracer(scene, o);
  EXPECT_EQ(tracer.sky_guide() != nullptr, guided);
  return tracer.Render(testing::SmallCamera(16, 16, 1000.0), pose, frame);
}

// The per-sample variance of the red channel over 4 frames of 1 spp.
double SampleVariance(bool guided) {
  double sum = 0, sum_sq = 0;
  int n = 0;
  for (int frame = 0; frame < 4; ++frame) {
    const RenderedFrame r = RenderFloor(1, frame, guided);
    for (size_t p = 0; p < r.linear.pixels.size(); p += 3) {
      const double v = r.linear.pixels[p];
      sum += v;
      sum_sq += v * v;
      ++n;
    }
  }
  const double mean = sum / n;
  return (sum_sq - n * mean * mean) / (n - 1);
}

class SkylitFloor : public ::testing::TestWithParam<bool> {};

TEST_P(SkylitFloor, HasTheFormFactorRadiance) {
  const double f = 4 * CornerFormFactor(0.5, 0.5, 1.0);
  ASSERT_NEAR(f, 0.2394, 1e-4);
  const RenderedFrame frame = RenderFloor(1024, 0, GetParam());
  double mean = 0;
  for (float v : frame.linear.pixels)
    mean += v;
  mean /= frame.linear.pixels.size();
  EXPECT_NEAR(mean, kRho * f, 0.002 * kRho * f);
}

INSTANTIATE_TEST_SUITE_P(GuidedOrCosine, SkylitFloor, ::testing::Bool());

// BSDF sampling alone: each sample is rho V with V ~ Bernoulli(F), variance rho^2 F (1 - F).
// With the environment's cosine-weighted next-event ray as well (the same density as the
// Lambert BSDF's, so the power heuristic gives each 1/2) a sample is rho (V1 + V2) / 2: half.
TEST(EnvironmentLight, CosineNextEventRaysHalveTheVarianceOfSkyLight) {
  const double f = 4 * CornerFormFactor(0.5, 0.5, 1.0);
  const double bsdf_only = kRho * kRho * f * (1 - f);
  EXPECT_NEAR(SampleVariance(false) / bsdf_only, 0.5, 0.08);
}

// The guide's rays go through the skylight more often: measured 0.61 of the cosine rays'
// variance (a guide that sampled the cosine again would give 1; one that missed the skylight,
// more).
TEST(EnvironmentLight, GuidedNextEventRaysCutTheVarianceOfSkyLight) {
  EXPECT_LT(SampleVariance(true) / SampleVariance(false), 0.75);
}

}  // namespace
}  // namespace codedvo::renderer
