// The sky guide (renderer/sky_guide.h): its binning, that its mixture is a density and Sample
// reports it, that its rays find a skylight, that it does not depend on the thread count, and
// that a room the sky never reaches traces no next-event rays to it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "renderer/path_tracer.h"
#include "renderer/ray_caster.h"
#include "renderer/sky_guide.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

using scenes::Vec3f;

constexpr double kPi = 3.14159265358979;
const Vec3f kUp = {0, 1, 0};
const Vec3f kUnderSkylight = {0.2f, 1e-3f, -0.1f};  // On the floor, under the skylight.

Vec3f RandomDirection(std::mt19937* rng) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float z = 2 * u(*rng) - 1, phi = 2 * static_cast<float>(kPi) * u(*rng);
  const float r = std::sqrt(std::fmax(0.0f, 1 - z * z));
  return {r * std::cos(phi), z, r * std::sin(phi)};
}

TEST(SkyGuide, BinsPhiAsAtan2Does) {
  std::mt19937 rng(3);
  int checked = 0;
  for (int i = 0; i < 100000; ++i) {
    const Vec3f w = RandomDirection(&rng);
    double phi = std::atan2(static_cast<double>(w.z), static_cast<double>(w.x)) / (2 * kPi);
    if (phi < 0) phi += 1;
    const double column = phi * SkyGuide::kColumns;
    if (std::fabs(column - std::round(column)) < 1e-5) continue;  // On a boundary: either.
    const int row =
        std::min(SkyGuide::kRows - 1, static_cast<int>((w.y + 1) / 2 * SkyGuide::kRows));
    ASSERT_EQ(SkyGuide::Bin(w), row * SkyGuide::kColumns + static_cast<int>(column))
        << w.x << " " << w.y << " " << w.z;
    ++checked;
  }
  EXPECT_GT(checked, 99000);
}

TEST(SkyGuide, OptionsCheckNamesTheField) {
  const auto message = [](SkyGuideOptions o) {
    try {
      o.Check();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SkyGuideOptions o;
  EXPECT_EQ(message(o), "no error");
  o.cells = 33;
  EXPECT_NE(message(o).find("sky_guide.cells"), std::string::npos);
  o = {};
  o.rays_per_point = 0;
  EXPECT_NE(message(o).find("sky_guide.rays_per_point"), std::string::npos);
  o = {};
  o.cosine_share = 0.0;
  EXPECT_NE(message(o).find("sky_guide.cosine_share"), std::string::npos);
}

class SkylightGuide : public ::testing::Test {
 protected:
  SkylightGuide() : scene_(testing::SkylightRoom(0.5f)), caster_(scene_) {}
  SkyGuide Build(int threads) const { return SkyGuide(scene_, caster_, {}, threads); }
  scenes::Scene scene_;
  RayCaster caster_;
};

// Sample's returned density is Pdf's at the drawn direction, and Pdf integrates to 1 over the
// sphere (midpoint rule on a grid 8x finer than the bins, in equal-area coordinates).
TEST_F(SkylightGuide, SampleReportsItsDensityWhichIntegratesToOne) {
  const SkyGuide guide = Build(2);
  const int sky = guide.Find(kUnderSkylight, kUp);
  ASSERT_GE(sky, 0);
  for (int i = 0; i < 1000; ++i) {
    Vec3f wi;
    const float u = (i + 0.5f) / 1000, v = std::fmod(i * 0.618034f, 1.0f);
    const float pdf = guide.Sample(sky, kUp, u, v, &wi);
    ASSERT_NEAR(pdf, guide.Pdf(sky, kUp, wi), 1e-5f * pdf) << u << " " << v;
  }
  const int nz = 8 * SkyGuide::kRows, nphi = 8 * SkyGuide::kColumns;
  double integral = 0;
  for (int iz = 0; iz < nz; ++iz)
    for (int ip = 0; ip < nphi; ++ip) {
      const double z = -1 + 2 * (iz + 0.5) / nz, phi = 2 * kPi * (ip + 0.5) / nphi;
      const double r = std::sqrt(1 - z * z);
      const Vec3f w = {static_cast<float>(r * std::cos(phi)), static_cast<float>(z),
                       static_cast<float>(r * std::sin(phi))};
      integral += guide.Pdf(sky, kUp, w) * 4 * kPi / (nz * nphi);
    }
  EXPECT_NEAR(integral, 1.0, 2e-3);
}

// Cosine rays from under the skylight reach the sky with probability F = 0.2394 (its form
// factor at the origin); the guide's, measured 0.55 of the time (its top row of bins reaches
// 41 degrees from the zenith, the skylight's corners 35).
TEST_F(SkylightGuide, ItsRaysFindTheSkylight) {
  const SkyGuide guide = Build(2);
  const int sky = guide.Find(kUnderSkylight, kUp);
  ASSERT_GE(sky, 0);
  int escaped = 0;
  constexpr int kRays = 4096;
  for (int i = 0; i < kRays; ++i) {
    Vec3f wi;
    guide.Sample(sky, kUp, (i % 64 + 0.5f) / 64, (i / 64 + 0.5f) / 64, &wi);
    escaped += !caster_.Occluded(kUnderSkylight, wi, 0.0f, std::numeric_limits<float>::infinity());
  }
  EXPECT_GT(escaped / static_cast<double>(kRays), 0.45);
}

TEST_F(SkylightGuide, DoesNotDependOnTheThreadCount) {
  const SkyGuide one = Build(1), four = Build(4);
  EXPECT_EQ(one.histograms(), four.histograms());
  EXPECT_EQ(one.no_sky_slots(), four.no_sky_slots());
  std::mt19937 rng(5);
  for (int i = 0; i < 1000; ++i) {
    const Vec3f x = {std::uniform_real_distribution<float>(-2, 2)(rng), 1e-3f,
                     std::uniform_real_distribution<float>(-2, 2)(rng)};
    const int sky = one.Find(x, kUp);
    ASSERT_EQ(sky, four.Find(x, kUp));
    if (sky == SkyGuide::kNoSky) continue;
    const Vec3f w = RandomDirection(&rng);
    ASSERT_EQ(one.Pdf(sky, kUp, w), four.Pdf(sky, kUp, w));
  }
}

// Inside a closed box the sky is never seen (its outside faces see it): the inside's slots are
// kNoSky, no next-event ray goes to the sky (fewer rays than with cosine sky rays) and the box
// stays black.
TEST(SkyGuide, ASealedRoomTracesNoSkyRays) {
  scenes::Scene scene;
  scene.name = "box";
  scene.materials.push_back(testing::Diffuse(0.8f));
  testing::AddInwardCube(&scene, 1.0f, 0);
  RenderOptions o;
  o.spp = 16;
  o.environment = {1, 1, 1};
  o.threads = 2;
  const PathTracer guided(scene, o);
  ASSERT_NE(guided.sky_guide(), nullptr);
  for (const Vec3f x : {Vec3f{0.3f, -0.999f, 0.2f}, Vec3f{-0.9f, -0.999f, 0.8f}})
    EXPECT_EQ(guided.sky_guide()->Find(x, kUp), SkyGuide::kNoSky);
  EXPECT_GT(guided.sky_guide()->histograms(), 0);  // Outside.
  o.cosine_sky_rays = true;
  const PathTracer cosine(scene, o);
  const PinholeCamera camera = testing::SmallCamera(8, 8, 8.0);
  const RenderedFrame a = guided.Render(camera, Eigen::Isometry3d::Identity(), 0);
  const RenderedFrame b = cosine.Render(camera, Eigen::Isometry3d::Identity(), 0);
  for (float v : a.linear.pixels)
    ASSERT_EQ(v, 0.0f);
  EXPECT_LT(a.rays, b.rays * 2 / 3);
}

}  // namespace
}  // namespace codedvo::renderer
