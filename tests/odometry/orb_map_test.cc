// The ORB backend's map and matcher on synthetic keyframes (odometry/orb_map.h,
// odometry/orb_matcher.h): matching for triangulation, culled keyframes following their parent,
// and the point descriptor kept up to date with the observations.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <utility>
#include <vector>

#include "odometry/orb_map.h"
#include "odometry/orb_matcher.h"
#include "tests/odometry/solver_test_util.h"

namespace codedvo::odometry {
namespace {

using testing::MakePose;
using testing::TestIntrinsics;

OrbDescriptor RandomDescriptor(std::mt19937_64* rng) {
  return {(*rng)(), (*rng)(), (*rng)(), (*rng)()};
}

// d with `bits` of its bits flipped (the first ones of each word in turn).
OrbDescriptor Flip(OrbDescriptor d, int bits) {
  for (int b = 0; b < bits; ++b)
    d[b % 4] ^= 1ull << (b / 4);
  return d;
}

// A keyframe at cam_from_world whose keypoints are the given pixels (level 0, angle 0), with
// depth where depth_m > 0; grid and right_u as MakeFrameFeatures makes them.
KeyFrame MakeKeyFrame(const Eigen::Isometry3d& cam_from_world,
                      const std::vector<Eigen::Vector2d>& pixels, const std::vector<float>& depth_m,
                      const std::vector<OrbDescriptor>& descriptors) {
  const Intrinsics k = TestIntrinsics();
  OrbFeatures orb;
  orb.level_scales = {1.0, 1.2, 1.44, 1.728, 2.0736, 2.48832, 2.985984, 3.5831808};
  for (size_t i = 0; i < pixels.size(); ++i) {
    orb.keypoints.push_back(
        {static_cast<float>(pixels[i].x()), static_cast<float>(pixels[i].y()), 0, 0.0f, 0.0f});
    orb.descriptors.push_back(descriptors[i]);
  }
  Image depth(k.width, k.height, 1, 0.0f);
  for (size_t i = 0; i < pixels.size(); ++i)
    depth.At(static_cast<int>(std::lround(pixels[i].x())),
             static_cast<int>(std::lround(pixels[i].y()))) = depth_m[i];
  KeyFrame kf;
  kf.cam_from_world = cam_from_world;
  kf.features = MakeFrameFeatures(std::move(orb), depth, k, 0.2 * k.fx, 0.0);
  kf.points.assign(pixels.size(), kNoPoint);
  return kf;
}

// Two keyframes 30 cm apart seeing 200 scene points 4-8 m away (integer pixels in the first, so
// that its depth samples are exact), each point's descriptor a few bits apart between them.
class TriangulationMatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const Intrinsics k = TestIntrinsics();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(40, 600), v(40, 440), z(4, 8);
    const Eigen::Isometry3d cam1_from_world = MakePose({0, 0.02, 0}, {0, 0, 0});
    const Eigen::Isometry3d cam2_from_world = MakePose({0.01, -0.03, 0}, {-0.3, 0.02, 0.05});
    std::set<std::pair<int, int>> used;
    while (pixels1_.size() < 200) {
      const Eigen::Vector2d px1(std::round(u(rng)), std::round(v(rng)));
      if (!used.insert({static_cast<int>(px1.x()) / 6, static_cast<int>(px1.y()) / 6}).second)
        continue;  // One point per 6x6 px cell: no two candidates in one window.
      const double depth = z(rng);
      const Eigen::Vector3d world =
          cam1_from_world.inverse() * k.BackProject(px1.x(), px1.y(), depth);
      const Eigen::Vector3d in2 = cam2_from_world * world;
      const Eigen::Vector2d px2 = k.Project(in2);
      if (!k.Contains(px2)) continue;
      const OrbDescriptor d = RandomDescriptor(&rng);
      pixels1_.push_back(px1);
      depth1_.push_back(static_cast<float>(depth));
      descriptors1_.push_back(d);
      pixels2_.push_back(px2);
      depth2_.push_back(static_cast<float>(in2.z()));
      descriptors2_.push_back(Flip(d, 10));
    }
    kf1_ = MakeKeyFrame(cam1_from_world, pixels1_, depth1_, descriptors1_);
    kf2_ = MakeKeyFrame(cam2_from_world, pixels2_, depth2_, descriptors2_);
  }

  std::vector<Eigen::Vector2d> pixels1_, pixels2_;
  std::vector<float> depth1_, depth2_;
  std::vector<OrbDescriptor> descriptors1_, descriptors2_;
  KeyFrame kf1_, kf2_;
};

TEST_F(TriangulationMatchTest, FindsEveryPairAndNoWrongOne) {
  const auto pairs = MatchForTriangulation(kf1_, kf2_, TestIntrinsics(), 5.0);
  ASSERT_EQ(pairs.size(), 200u);
  for (const auto& [i, j] : pairs)
    EXPECT_EQ(i, j);
}

// Keypoints that already see a map point, and those of kf1 without depth, are left out; a
// descriptor too far (over kMatchLow) does not match.
TEST_F(TriangulationMatchTest, SkipsMappedDepthlessAndDissimilarKeypoints) {
  kf1_.points[0] = 7;
  kf2_.points[1] = 8;
  kf1_.features.depth_m[2] = 0.0f;
  kf2_.features.orb.descriptors[3] = Flip(descriptors1_[3], 60);
  const auto pairs = MatchForTriangulation(kf1_, kf2_, TestIntrinsics(), 5.0);
  EXPECT_EQ(pairs.size(), 196u);
  for (const auto& [i, j] : pairs) {
    EXPECT_EQ(i, j);
    EXPECT_GT(i, 3);
  }
}

// A decoy keypoint with the same descriptor, 4 px off the epipolar line but inside the window,
// is rejected by the epipolar test; the true one 1 px along the search window is taken.
TEST_F(TriangulationMatchTest, RejectsCandidatesOffTheEpipolarLine) {
  const Intrinsics k = TestIntrinsics();
  const Eigen::Isometry3d cam2_from_cam1 = kf2_.cam_from_world * kf1_.cam_from_world.inverse();
  const Eigen::Vector3d ray = k.BackProject(pixels1_[0].x(), pixels1_[0].y(), 1.0);
  const Eigen::Vector2d a = k.Project(cam2_from_cam1 * (ray * 3.0));
  const Eigen::Vector2d b = k.Project(cam2_from_cam1 * (ray * 12.0));
  const Eigen::Vector2d along = (b - a).normalized();
  const Eigen::Vector2d normal(-along.y(), along.x());
  std::vector<Eigen::Vector2d> pixels2 = {pixels2_[0] + 1.0 * along, pixels2_[0] + 4.0 * normal};
  KeyFrame kf1 = MakeKeyFrame(kf1_.cam_from_world, {pixels1_[0]}, {depth1_[0]}, {descriptors1_[0]});
  KeyFrame kf2 = MakeKeyFrame(kf2_.cam_from_world, pixels2, {depth2_[0], depth2_[0]},
                              {descriptors2_[0], descriptors1_[0]});  // The decoy is closer.
  auto pairs = MatchForTriangulation(kf1, kf2, k, 5.0);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].second, 0);
  // Without the true one, nothing matches.
  kf2.points[0] = 5;
  EXPECT_TRUE(MatchForTriangulation(kf1, kf2, k, 5.0).empty());
}

// A culled keyframe's pose follows its parent through a chain of culls, with its pose relative
// to the parent as it was at culling; it loses its points and its edges.
TEST(OrbMapTest, CulledKeyFramesFollowTheirParents) {
  OrbMap map;
  map.level_scales = {1.0, 1.2};
  FrameFeatures f;
  f.orb.level_scales = map.level_scales;
  f.orb.keypoints.resize(1);
  f.orb.descriptors.resize(1);
  f.depth_m = {2.0f};
  f.right_u = {10.0};
  const Eigen::Isometry3d a = MakePose({0, 0.1, 0}, {0.1, 0, 0});
  const Eigen::Isometry3d b = MakePose({0, 0.2, 0}, {0.2, 0, 0});
  const Eigen::Isometry3d c = MakePose({0.1, 0, 0}, {0, 0.3, 0});
  for (const auto& pose : {a, b, c})
    map.AddKeyFrame(0, pose, f);
  map.points.resize(1);
  for (int kf = 0; kf < 3; ++kf)
    map.AddObservation(0, kf, 0);
  map.keyframes[0].covisibility[1] = 20;
  map.keyframes[1].covisibility[0] = 20;
  map.SetKeyFrameBad(0, 1);
  EXPECT_TRUE(map.keyframes[0].bad);
  EXPECT_EQ(map.keyframes[0].points[0], kNoPoint);
  EXPECT_EQ(map.points[0].observations.count(0), 0u);
  EXPECT_TRUE(map.keyframes[1].covisibility.empty());
  map.SetKeyFrameBad(1, 2);
  // Moving the last keyframe moves both culled ones rigidly with it.
  const Eigen::Isometry3d moved = MakePose({0, 0, 0.3}, {1, 2, 3});
  map.keyframes[2].cam_from_world = moved;
  const Eigen::Isometry3d expect_a = a * b.inverse() * b * c.inverse() * moved;
  EXPECT_TRUE(map.KeyFrameCamFromWorld(0).isApprox(expect_a, 1e-12));
  EXPECT_TRUE(map.KeyFrameCamFromWorld(1).isApprox(b * c.inverse() * moved, 1e-12));
  EXPECT_TRUE(map.KeyFrameCamFromWorld(2).isApprox(moved, 1e-12));
}

// A map of five keyframes seeing ten points: keyframe 0 sees all at level 1 and depth 2 m.
OrbMap MapSeenBy(const std::vector<std::vector<int>>& levels_of_others) {
  OrbMap map;
  map.level_scales = {1.0, 1.2, 1.44, 1.728};
  auto features = [&](int level) {
    FrameFeatures f;
    f.orb.level_scales = map.level_scales;
    f.orb.keypoints.assign(10, OrbKeypoint{0, 0, level, 0, 0});
    f.orb.descriptors.resize(10);
    f.depth_m.assign(10, 2.0f);
    f.right_u.assign(10, 1.0);
    return f;
  };
  map.AddKeyFrame(0, Eigen::Isometry3d::Identity(), features(1));
  for (const std::vector<int>& levels : levels_of_others)
    map.AddKeyFrame(0, Eigen::Isometry3d::Identity(), features(levels[0]));
  map.points.resize(10);
  for (int p = 0; p < 10; ++p) {
    map.AddObservation(p, 0, p);
    for (size_t o = 0; o < levels_of_others.size(); ++o) {
      if (p >= static_cast<int>(levels_of_others[o].size()) || levels_of_others[o][p] < 0) continue;
      map.keyframes[o + 1].features.orb.keypoints[p].level = levels_of_others[o][p];
      map.AddObservation(p, static_cast<int>(o) + 1, p);
    }
  }
  return map;
}

TEST(OrbMapTest, RedundantWhenThreeOthersSeeNearlyAllCloseThings) {
  const std::vector<int> all(10, 1);
  std::vector<int> nine(10, 1);
  nine[4] = -1;
  // Three others see every point: redundant. Two others: not.
  EXPECT_TRUE(MapSeenBy({all, all, all}).IsRedundant(0, 3.0));
  EXPECT_FALSE(MapSeenBy({all, all}).IsRedundant(0, 3.0));
  // One point seen by only two others: 9 of 10 is not over 90 %.
  EXPECT_FALSE(MapSeenBy({all, all, nine}).IsRedundant(0, 3.0));
  EXPECT_TRUE(MapSeenBy({all, all, nine, all}).IsRedundant(0, 3.0));
  // Observations two levels coarser (level 3 against 1) do not count; one coarser does.
  const std::vector<int> coarse(10, 3), next(10, 2);
  EXPECT_FALSE(MapSeenBy({all, all, coarse}).IsRedundant(0, 3.0));
  EXPECT_TRUE(MapSeenBy({all, all, next}).IsRedundant(0, 3.0));
  // Far keypoints (beyond ThDepth) are not counted: with none close, nothing is redundant.
  EXPECT_FALSE(MapSeenBy({all, all, all}).IsRedundant(0, 1.5));
}

// The descriptor is the observation with the least median distance to the others, recomputed
// when an observation comes or goes, and only then.
TEST(OrbMapTest, PointDescriptorFollowsItsObservations) {
  std::mt19937_64 rng(9);
  const OrbDescriptor base = RandomDescriptor(&rng);
  OrbMap map;
  map.level_scales = {1.0, 1.2};
  // Observation 0 is an outlier; 1-3 are base with 10, 0 and 3 bits flipped (the first ones).
  const std::vector<OrbDescriptor> seen = {RandomDescriptor(&rng), Flip(base, 10), base,
                                           Flip(base, 3)};
  for (const OrbDescriptor& d : seen) {
    FrameFeatures f;
    f.orb.level_scales = map.level_scales;
    f.orb.keypoints.resize(1);
    f.orb.descriptors = {d};
    f.depth_m = {1.0f};
    f.right_u = {5.0};
    map.AddKeyFrame(0, Eigen::Isometry3d::Identity(), f);
  }
  map.points.resize(1);
  map.points[0].position = Eigen::Vector3d(0, 0, 1);
  map.AddObservation(0, 0, 0);
  map.AddObservation(0, 1, 0);
  map.UpdatePoint(0);
  // Two observations: both have the same median; the first wins.
  EXPECT_EQ(map.points[0].descriptor, seen[0]);
  map.AddObservation(0, 2, 0);
  map.AddObservation(0, 3, 0);
  map.UpdatePoint(0);
  // Median distances to the others (self included): 0 -> ~128, 1 -> 7, 2 -> 3, 3 -> 3.
  EXPECT_EQ(map.points[0].descriptor, seen[2]);
  EXPECT_FALSE(map.points[0].descriptor_stale);
  // Without a change of observations the descriptor is kept, even if a keypoint's changed.
  map.keyframes[2].features.orb.descriptors[0] = seen[0];
  map.UpdatePoint(0);
  EXPECT_EQ(map.points[0].descriptor, seen[2]);
  map.EraseObservation(0, 2);
  EXPECT_TRUE(map.points[0].descriptor_stale);
  map.UpdatePoint(0);
  EXPECT_EQ(map.points[0].descriptor, seen[1]);  // 0 -> ~128, 1 -> 7, 3 -> 7: the first.
}

}  // namespace
}  // namespace codedvo::odometry
