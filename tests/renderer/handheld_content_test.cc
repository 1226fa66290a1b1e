// What the builtin handheld sequences show: for every builtin scene, the default 300-frame
// builtin:handheld sequence (default options and seeds) must look into the room's content, not
// at a wall, so that a depth net and a feature tracker can learn from it. Depth comes from
// primary rays alone (RenderPrimaryDepth, the path tracer's depth bit for bit) at 160 x 120, the
// ICL-NUIM intrinsics scaled by 1/4.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/depth_layers.h"
#include "renderer/depth_statistics.h"
#include "renderer/handheld_trajectory.h"
#include "renderer/ray_caster.h"
#include "scenes/builtin_scenes.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

struct Sequence {
  Trajectory poses;
  DepthStatistics depth{LinspaceDepthsM(0.5, 6.0, 27)};
};

Sequence DefaultSequence(const std::string& name) {
  const scenes::Scene scene = scenes::MakeBuiltinScene(name, 1);
  const RayCaster caster(scene);
  Sequence s;
  s.poses = MakeHandheldTrajectory(scene, caster, HandheldOptions());
  for (const StampedPose& pose : s.poses.poses)
    s.depth.AddFrame(RenderPrimaryDepth(caster, testing::QuarterVga(), pose.WorldFromCam()));
  return s;
}

class HandheldContent : public ::testing::TestWithParam<std::string> {};

// Asserted, per scene:
// - every frame: at least 99 % of its pixels hit geometry (the rooms are closed) and its median
//   depth lies in [0.7, 6] m (not a wall filling the view from arm's length, not a corridor's
//   far end: inside the bank's range);
// - the median over frames of the per-frame median depth is in [1.2, 4] m;
// - p90 - p10 of a frame's depths is at least 0.6 m in at least 80 % of the frames;
// - at least 15 of the 27 layers of the default bank (linspace(0.5, 6, 27) m, assigned by
//   NearestLayerInInverseDepth) hold at least 0.1 % (kOccupiedLayerFraction) of the valid pixels.
// - and, as a handheld camera moves, upright (camera y within 25 degrees of world down, roll
//   below 5 degrees) and turning smoothly (below 90 deg/s: 3 degrees per frame) everywhere.
TEST_P(HandheldContent, DefaultSequenceLooksIntoTheRoom) {
  const Sequence seq = DefaultSequence(GetParam());
  const DepthStatistics& s = seq.depth;
  ASSERT_EQ(s.frames(), 300);
  for (size_t i = 0; i < seq.poses.size(); ++i) {
    const Eigen::Matrix3d r = seq.poses.poses[i].WorldFromCam().linear();
    EXPECT_GT(r.col(1).dot(Eigen::Vector3d(0, -1, 0)), 0.9) << "frame " << i;
    EXPECT_LT(std::fabs(r.col(0).y()), std::sin(5 * M_PI / 180)) << "frame " << i;
    if (i == 0) continue;
    const Eigen::Matrix3d prev = seq.poses.poses[i - 1].WorldFromCam().linear();
    EXPECT_LT(Eigen::AngleAxisd(prev.transpose() * r).angle(), 3 * M_PI / 180) << "frame " << i;
  }
  const int pixels = 160 * 120;
  int wide = 0;
  for (int i = 0; i < s.frames(); ++i) {
    const FrameDepth& f = s.per_frame()[i];
    EXPECT_GE(f.valid_pixels, 0.99 * pixels) << "frame " << i;
    EXPECT_GE(f.median_m, 0.7) << "frame " << i;
    EXPECT_LE(f.median_m, 6.0) << "frame " << i;
    wide += f.p90_m - f.p10_m >= 0.6;
  }
  const nlohmann::json j = s.ToJson();
  const double median = j["frame_median_m"]["p50"];
  std::printf(
      "%s: depth p10/p50/p90 %.2f/%.2f/%.2f m; frame median p10/p50/p90 %.2f/%.2f/%.2f m; "
      "frame spread p10/p50/p90 %.2f/%.2f/%.2f m; spread >= 0.6 m in %d/300 frames; "
      "%d/27 layers occupied\n",
      GetParam().c_str(), s.Percentile(10), s.Percentile(50), s.Percentile(90),
      double(j["frame_median_m"]["p10"]), median, double(j["frame_median_m"]["p90"]),
      double(j["frame_spread_m"]["p10"]), double(j["frame_spread_m"]["p50"]),
      double(j["frame_spread_m"]["p90"]), wide, s.OccupiedLayers());
  EXPECT_GE(median, 1.2);
  EXPECT_LE(median, 4.0);
  EXPECT_GE(wide, 240);  // 80 % of 300.
  EXPECT_GE(s.OccupiedLayers(kOccupiedLayerFraction), 15);
}

INSTANTIATE_TEST_SUITE_P(BuiltinScenes, HandheldContent,
                         ::testing::ValuesIn(scenes::BuiltinSceneNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
}  // namespace codedvo::renderer
