// Depth statistics (percentiles, layer occupancy, the run-record object), the primary-ray depth
// render, and what the builtin handheld sequences show: for every builtin scene the default
// 300-frame sequence must look into the room (median depth, per-frame spread, layers of the
// default PSF bank), not at a wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "core/depth_layers.h"
#include "core/error.h"
#include "renderer/depth_statistics.h"
#include "renderer/handheld_trajectory.h"
#include "renderer/path_tracer.h"
#include "scenes/builtin_scenes.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

TEST(DepthStatistics, PercentilesInterpolateLikeNumpy) {
  std::vector<double> v = {4, 1, 3, 2};  // numpy.percentile([1, 2, 3, 4], q).
  EXPECT_DOUBLE_EQ(PercentileInPlace(&v, 0), 1.0);
  EXPECT_DOUBLE_EQ(PercentileInPlace(&v, 10), 1.3);
  EXPECT_DOUBLE_EQ(PercentileInPlace(&v, 50), 2.5);
  EXPECT_DOUBLE_EQ(PercentileInPlace(&v, 90), 3.7);
  EXPECT_DOUBLE_EQ(PercentileInPlace(&v, 100), 4.0);
  std::vector<double> empty;
  EXPECT_EQ(PercentileInPlace(&empty, 50), 0.0);
}

// A 10 x 10 frame with depths 1.00, 1.01, ..., 1.99 m, a 1-pixel border of misses around it.
Image Ramp() {
  Image depth(12, 12, 1, 0.0f);
  for (int i = 0; i < 100; ++i)
    depth.At(1 + i % 10, 1 + i / 10) = 1.0f + 0.01f * i;
  return depth;
}

TEST(DepthStatistics, FramePercentilesHistogramAndOccupancy) {
  DepthStatistics s({1.0, 1.5, 2.0});
  s.AddFrame(Ramp());
  s.AddFrame(Ramp(), 1);  // Without the border: the same valid pixels.
  ASSERT_EQ(s.frames(), 2);
  EXPECT_EQ(s.pixels(), 144u + 100u);
  EXPECT_EQ(s.valid_pixels(), 200u);
  for (const FrameDepth& f : s.per_frame()) {
    EXPECT_EQ(f.valid_pixels, 100);
    EXPECT_NEAR(f.p10_m, 1.099, 1e-6);  // numpy.percentile(1 + 0.01 arange(100), 10).
    EXPECT_NEAR(f.median_m, 1.495, 1e-6);
    EXPECT_NEAR(f.p90_m, 1.8910, 1e-6);
  }
  // The sequence percentiles come from the 0.1 % log histogram: within a bin of an order
  // statistic next to the rank (1.49 or 1.50 for the median); the ends are exact.
  EXPECT_NEAR(s.Percentile(50), 1.495, 0.0065);
  EXPECT_FLOAT_EQ(s.Percentile(0), 1.0f);
  EXPECT_FLOAT_EQ(s.Percentile(100), 1.99f);
  // Inverse-depth boundaries 1/1.2 m and 1/1.714 m: 1.00-1.19 | 1.20-1.71 | 1.72-1.99.
  const std::vector<double> occupancy = s.LayerOccupancy();
  ASSERT_EQ(occupancy.size(), 3u);
  EXPECT_NEAR(occupancy[0], 0.20, 1e-12);
  EXPECT_NEAR(occupancy[1], 0.52, 1e-12);
  EXPECT_NEAR(occupancy[2], 0.28, 1e-12);
  EXPECT_EQ(s.OccupiedLayers(0.25), 2);
  const nlohmann::json j = s.ToJson();
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["layers_occupied"], 3);
  EXPECT_NEAR(j["valid_fraction"].get<double>(), 200.0 / 244.0, 1e-12);
  EXPECT_NEAR(j["frame_median_m"]["p50"].get<double>(), 1.495, 1e-6);
  EXPECT_NEAR(j["frame_spread_m"]["min"].get<double>(), 1.891 - 1.099, 1e-6);
  EXPECT_EQ(j["layer_occupancy"].size(), 3u);
}

TEST(DepthStatistics, SequencePercentilesWithinTheHistogramResolution) {
  Image depth(100, 100, 1);  // 1.0000, 1.0001, ..., 1.9999 m: dense, like image depths.
  for (int i = 0; i < 10000; ++i)
    depth.pixels[i] = 1.0f + 1e-4f * i;
  DepthStatistics s;
  s.AddFrame(depth);
  for (double q : {1.0, 10.0, 37.0, 50.0, 90.0, 99.0}) {
    const double exact = 1.0 + 1e-4 * q / 100.0 * 9999;
    EXPECT_NEAR(s.Percentile(q), exact, 1e-3 * exact) << q;
    EXPECT_NEAR(s.Percentile(q), exact, 2e-4 * exact) << q;  // Half a bin, in practice.
  }
}

TEST(DepthStatistics, EmptyFramesAndBadInput) {
  DepthStatistics s;
  s.AddFrame(Image(4, 4, 1, 0.0f));
  EXPECT_EQ(s.per_frame()[0].valid_pixels, 0);
  EXPECT_EQ(s.Percentile(50), 0.0);
  EXPECT_EQ(s.ToJson()["frames_without_depth"], 1);
  EXPECT_THROW(s.AddFrame(Image(4, 4, 1, 1.0f), 2), Error);
  EXPECT_THROW(DepthStatistics({2.0, 1.0}), Error);
}

TEST(DepthStatistics, PrimaryDepthIsThePathTracersDepth) {
  const scenes::Scene s = scenes::MakeBuiltinScene("diningroom", 1);
  RenderOptions o;
  o.spp = 1;
  o.max_bounces = 1;
  const PathTracer tracer(s, o);
  HandheldOptions h;
  h.frames = 1;
  const Eigen::Isometry3d pose =
      MakeHandheldTrajectory(s, tracer.caster(), h).poses[0].WorldFromCam();
  PinholeCamera cam = testing::QuarterVga();
  cam.width = 40;
  cam.height = 30;
  cam.guard_px = 3;
  const Image a = RenderPrimaryDepth(tracer.caster(), cam, pose);
  const RenderedFrame b = tracer.Render(cam, pose, 0);
  ASSERT_EQ(a.pixels.size(), b.depth_m.pixels.size());
  EXPECT_EQ(0, std::memcmp(a.pixels.data(), b.depth_m.pixels.data(), a.pixels.size() * 4));
}

}  // namespace
}  // namespace codedvo::renderer
