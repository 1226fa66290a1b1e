// Umeyama alignment and ATE: a synthetic trajectory under a known SE(3) / Sim(3) transform plus
// small noise gives the transform back and the ATE of the noise; the figures agree with evo's
// algorithm (golden values from tests/evaluator/evo_reference.py, numpy).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.h"
#include "evaluator/trajectory_metrics.h"

namespace codedvo {
namespace {

Eigen::Matrix3d Rotation(double ax, double ay, double az) {
  return (Eigen::AngleAxisd(az, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(ay, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(ax, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A non-planar 3D path with changing orientation, 30 Hz.
Trajectory Path(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Rotation(0.01 * i, 0.03 * i, -0.02 * i);
    pose.translation() = Eigen::Vector3d(std::sin(0.1 * i), 0.3 * std::cos(0.07 * i), 0.02 * i);
    t.poses.push_back(MakeStampedPose(10.0 + i / 30.0, pose));
  }
  return t;
}

// est = X * gt (positions scaled by s about the world origin), plus isotropic noise.
Trajectory Transform(const Trajectory& gt, const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                     double s, double noise_m, std::vector<Eigen::Vector3d>* noise) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal(0.0, noise_m);
  Trajectory est;
  for (const StampedPose& p : gt.poses) {
    const Eigen::Vector3d n(normal(rng), normal(rng), normal(rng));
    if (noise) noise->push_back(n);
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = r * p.WorldFromCam().linear();
    pose.translation() = s * (r * p.translation_m) + t + n;
    est.poses.push_back(MakeStampedPose(p.timestamp_s, pose));
  }
  return est;
}

TEST(Alignment, RecoversSe3AndReportsTheNoise) {
  const Trajectory gt = Path(300);
  const Eigen::Matrix3d r = Rotation(0.4, -1.1, 2.0);
  const Eigen::Vector3d t(3, -1, 0.5);
  std::vector<Eigen::Vector3d> noise;
  const Trajectory est = Transform(gt, r, t, 1.0, 0.005, &noise);
  const AteResult ate = ComputeAte(gt, est, AteOptions{});
  // The estimate is mapped onto gt: the alignment is the inverse transform.
  EXPECT_LT((ate.alignment.rotation - r.transpose()).norm(), 2e-3);
  EXPECT_LT((ate.alignment.translation - (-r.transpose() * t)).norm(), 5e-3);
  EXPECT_EQ(ate.alignment.scale, 1.0);
  // ATE equals the RMS of the noise (up to what the fit absorbs: 6 of 900 dof).
  double ms = 0;
  for (const auto& n : noise)
    ms += n.squaredNorm();
  const double noise_rms = std::sqrt(ms / noise.size());
  EXPECT_NEAR(ate.stats.rmse, noise_rms, 0.02 * noise_rms);
  EXPECT_EQ(ate.stats.count, 300);
  EXPECT_EQ(ate.association.matched, 300);
}

TEST(Alignment, RecoversSim3ScaleExactlyWithoutNoise) {
  const Trajectory gt = Path(100);
  const Eigen::Matrix3d r = Rotation(-0.3, 0.2, 0.9);
  const Eigen::Vector3d t(-2, 4, 1);
  const Trajectory est = Transform(gt, r, t, 0.37, 0.0, nullptr);
  AteOptions options;
  options.align = AlignmentMode::kSim3;
  const AteResult ate = ComputeAte(gt, est, options);
  EXPECT_NEAR(ate.alignment.scale, 1.0 / 0.37, 1e-9);
  EXPECT_LT((ate.alignment.rotation - r.transpose()).norm(), 1e-9);
  EXPECT_LT(ate.stats.max, 1e-9);
  // SE(3) alone cannot undo the scale.
  EXPECT_GT(ComputeAte(gt, est, AteOptions{}).stats.rmse, 0.1);
}

TEST(Alignment, Sim3WithNoiseReportsTheNoise) {
  const Trajectory gt = Path(300);
  std::vector<Eigen::Vector3d> noise;
  const Trajectory est = Transform(gt, Rotation(1, 2, 3), {1, 1, 1}, 2.5, 0.01, &noise);
  AteOptions options;
  options.align = AlignmentMode::kSim3;
  const AteResult ate = ComputeAte(gt, est, options);
  EXPECT_NEAR(ate.alignment.scale, 1 / 2.5, 2e-3);
  double ms = 0;
  for (const auto& n : noise)
    ms += n.squaredNorm();
  // Errors are measured in the reference frame: the noise shrinks by the scale.
  EXPECT_NEAR(ate.stats.rmse, std::sqrt(ms / noise.size()) / 2.5, 0.002);
}

TEST(Alignment, DegenerateAndStatistics) {
  Eigen::Matrix3Xd x(3, 2);
  x << 0, 1, 0, 0, 0, 0;
  EXPECT_THROW(UmeyamaAlignment(x, x, false), Error);
  // numpy semantics: population std, median of an even count is the mean of the middle two.
  const ErrorStats s = ComputeErrorStats({4, 1, 3, 2});
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.sse, 30);
  EXPECT_EQ(s.min, 1);
  EXPECT_EQ(s.max, 4);
  EXPECT_DOUBLE_EQ(ComputeErrorStats({5, 1, 3}).median, 3);
}

// Golden values: evo's associate + umeyama_alignment + APE statistics (evo_reference.py).
TEST(EvoAgreement, MatchesEvoApeAlignedAndScaled) {
  const std::string dir = std::string(CODEDVO_TEST_DIR) + "/evaluator/data/";
  const Trajectory gt = ReadTumTrajectory(dir + "evo_gt.txt");
  const Trajectory est = ReadTumTrajectory(dir + "evo_est.txt");
  struct Case {
    AlignmentMode mode;
    double rmse, mean, median, std, min, max, sse, scale;
  };
  const Case cases[] = {
      {AlignmentMode::kSe3, 0.15466720044228, 0.146340019207507, 0.144501758782089,
       0.0500653739724286, 0.0391364653339646, 0.220671715358204, 0.574126629423662, 1},
      {AlignmentMode::kSim3, 0.015197755386025, 0.0151492944534344, 0.0152828851822326,
       0.00121270208072405, 0.0125056336540017, 0.0170891439921366, 0.00554332245056283,
       1.24796771875249},
      {AlignmentMode::kNone, 2.45007511533293, 2.43977140249297, 2.45617855392344,
       0.224462857397779, 2.11002202253142, 2.7793117469508, 144.068833698568, 1}};
  for (const Case& c : cases) {
    AteOptions options;
    options.align = c.mode;
    const AteResult ate = ComputeAte(gt, est, options);
    SCOPED_TRACE(AlignmentModeName(c.mode));
    EXPECT_EQ(ate.association.matched, 24);
    EXPECT_NEAR(ate.stats.rmse, c.rmse, 1e-9);
    EXPECT_NEAR(ate.stats.mean, c.mean, 1e-9);
    EXPECT_NEAR(ate.stats.median, c.median, 1e-9);
    EXPECT_NEAR(ate.stats.std, c.std, 1e-9);
    EXPECT_NEAR(ate.stats.min, c.min, 1e-9);
    EXPECT_NEAR(ate.stats.max, c.max, 1e-9);
    EXPECT_NEAR(ate.stats.sse, c.sse, 1e-8);
    EXPECT_NEAR(ate.alignment.scale, c.scale, 1e-9);
  }
}

// RPE: (Q_i^-1 Q_j)^-1 (P_i^-1 P_j); a rigidly moved estimate has zero RPE, a known
// per-step drift shows up exactly.
TEST(Rpe, RigidMotionCancelsAndDriftIsMeasured) {
  const Trajectory gt = Path(61);
  const Trajectory moved = Transform(gt, Rotation(0.5, 0.1, -0.4), {2, 0, 1}, 1.0, 0.0, nullptr);
  RpeOptions options;
  const RpeResult zero = ComputeRpe(gt, moved, options);
  EXPECT_EQ(zero.pose_pairs.size(), 60u);
  EXPECT_LT(zero.translation_m.max, 1e-9);
  EXPECT_LT(zero.rotation_deg.max, 1e-6);
  // Translation drift: a world-frame offset of 1 cm per frame. Over j - i frames
  // E = [I, R_i^T (j - i) c], so the error is exactly (j - i) cm and the rotation error 0.
  // Rotation drift: the world rotated by 0.1 deg per frame about z; E is conjugate to
  // Rz((j - i) 0.1 deg), so the angle is exact.
  Trajectory shifted = gt, turned = gt;
  for (size_t i = 0; i < gt.size(); ++i) {
    shifted.poses[i].translation_m += Eigen::Vector3d(0.006, 0.0, 0.008) * double(i);
    Eigen::Isometry3d world = Eigen::Isometry3d::Identity();
    world.linear() = Rotation(0, 0, 0.1 * M_PI / 180 * double(i));
    turned.poses[i] = MakeStampedPose(gt.poses[i].timestamp_s, world * gt.poses[i].WorldFromCam());
  }
  const RpeResult one = ComputeRpe(gt, shifted, options);
  EXPECT_NEAR(one.translation_m.rmse, 0.01, 1e-9);
  EXPECT_NEAR(one.translation_m.min, 0.01, 1e-9);
  EXPECT_LT(one.rotation_deg.max, 1e-6);
  EXPECT_NEAR(ComputeRpe(gt, turned, options).rotation_deg.rmse, 0.1, 1e-6);
  // Delta 10 frames, consecutive pairs (0,10), (10,20), ...: 6 pairs of 10 cm and 1 deg.
  options.delta = 10;
  const RpeResult ten = ComputeRpe(gt, shifted, options);
  EXPECT_EQ(ten.pose_pairs.size(), 6u);
  EXPECT_NEAR(ten.translation_m.mean, 0.1, 1e-9);
  EXPECT_NEAR(ComputeRpe(gt, turned, options).rotation_deg.mean, 1.0, 1e-6);
  options.all_pairs = true;
  EXPECT_EQ(ComputeRpe(gt, shifted, options).pose_pairs.size(), 51u);
  // Seconds: 1/3 s at 30 Hz is 10 frames.
  options.all_pairs = false;
  options.delta = 1.0 / 3.0;
  options.delta_unit = RpeDeltaUnit::kSeconds;
  const RpeResult secs = ComputeRpe(gt, shifted, options);
  EXPECT_EQ(secs.pose_pairs.size(), 6u);
  EXPECT_EQ(secs.pose_pairs[1], std::make_pair(10, 20));
  EXPECT_NEAR(secs.translation_m.mean, 0.1, 1e-9);
  options.delta = 100;
  EXPECT_THROW(ComputeRpe(gt, shifted, options), Error);
}

}  // namespace
}  // namespace codedvo
