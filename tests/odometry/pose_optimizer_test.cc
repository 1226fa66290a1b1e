// OptimizePose on seeded synthetic correspondences: exact data (recovers the pose to rounding),
// noise with gross outliers (accuracy and which observations are flagged), monocular-only data,
// too few observations, points behind the camera, bad input.
#include "odometry/pose_optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/odometry/solver_test_util.h"

namespace codedvo::odometry {
namespace {

using testing::kBf;
using testing::kFocal;
using testing::kPi;
using testing::kScale;
using testing::MakePose;
using testing::Perturbed;
using testing::RandomDirection;
using testing::TestIntrinsics;

Eigen::Isometry3d TruePose() {
  return MakePose(Eigen::Vector3d(0.1, -0.3, 0.05), Eigen::Vector3d(0.4, -0.2, 1.5));
}

struct Correspondences {
  std::vector<PoseObservation> observations;
  std::vector<uint8_t> gross;  // 1 where the keypoint was moved 20-100 px off.
};

struct DataSpec {
  int count = 200;
  double stereo_fraction = 0.8;
  double noise_sigmas = 0;  // Gaussian pixel noise, in units of the level's sigma.
  double gross_fraction = 0;
};

// Keypoints uniform in the image with depth 1-5 m in front of pose, on pyramid levels 0-7.
Correspondences MakeCorrespondences(const Eigen::Isometry3d& cam_from_world, const DataSpec& spec,
                                    uint32_t seed) {
  const Intrinsics in = TestIntrinsics();
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  Correspondences out;
  for (int i = 0; i < spec.count; ++i) {
    const double u = 10 + unit(rng) * (in.width - 21), v = 10 + unit(rng) * (in.height - 21);
    const double z = 1 + 4 * unit(rng);
    const int level = static_cast<int>(unit(rng) * 8);
    const double sigma = std::pow(kScale, level);
    PoseObservation obs;
    obs.point_in_world = cam_from_world.inverse() * in.BackProject(u, v, z);
    obs.inv_sigma2 = 1 / (sigma * sigma);
    const double noise_u = spec.noise_sigmas * sigma * gauss(rng);
    obs.pixel = Eigen::Vector2d(u + noise_u, v + spec.noise_sigmas * sigma * gauss(rng));
    const bool stereo = unit(rng) < spec.stereo_fraction;
    const double noise_r = spec.noise_sigmas * sigma * gauss(rng);
    const bool gross = unit(rng) < spec.gross_fraction;
    if (gross) {
      const double angle = 2 * kPi * unit(rng), offset = 20 + 80 * unit(rng);
      obs.pixel += offset * Eigen::Vector2d(std::cos(angle), std::sin(angle));
    }
    // A gross keypoint keeps its depth: its u_R moves with u.
    if (stereo) obs.right_u = obs.pixel.x() - noise_u - kBf / z + noise_r;
    out.observations.push_back(obs);
    out.gross.push_back(gross);
  }
  return out;
}

double RotationErrorRad(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}
// Distance of the camera centres.
double CentreErrorM(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse().translation() - b.inverse().translation()).norm();
}
int Count(const std::vector<uint8_t>& flags) {
  int n = 0;
  for (uint8_t f : flags)
    n += f != 0;
  return n;
}

TEST(PoseOptimizerTest, ExactDataRecoversThePose) {
  const Eigen::Isometry3d truth = TruePose();
  const Correspondences data = MakeCorrespondences(truth, DataSpec{}, 1);
  std::mt19937 rng(11);
  Eigen::Isometry3d pose = Perturbed(truth, 0.05, 3, rng);
  ASSERT_GT(CentreErrorM(pose, truth), 0.04);
  std::vector<uint8_t> outlier;
  const int inliers = OptimizePose(data.observations, TestIntrinsics(), kBf, {}, &pose, &outlier);
  EXPECT_EQ(inliers, 200);
  ASSERT_EQ(outlier.size(), 200u);
  EXPECT_EQ(Count(outlier), 0);
  EXPECT_LT(CentreErrorM(pose, truth), 1e-6);
  EXPECT_LT(RotationErrorRad(pose, truth), 1e-6);
  EXPECT_LT((pose.linear().transpose() * pose.linear() - Eigen::Matrix3d::Identity()).norm(),
            1e-12);
}

TEST(PoseOptimizerTest, ConvergesInAFewSteps) {
  // Exact analytic Jacobians make the (barely damped) steps Gauss-Newton's, quadratic near the
  // solution: one round of 4 steps reaches the truth from 5 cm / 3 degrees.
  const Eigen::Isometry3d truth = TruePose();
  const Correspondences data = MakeCorrespondences(truth, DataSpec{}, 8);
  std::mt19937 rng(18);
  Eigen::Isometry3d pose = Perturbed(truth, 0.05, 3, rng);
  PoseOptimizerOptions options;
  options.rounds = 1;
  options.iterations = 4;
  std::vector<uint8_t> outlier;
  EXPECT_EQ(OptimizePose(data.observations, TestIntrinsics(), kBf, options, &pose, &outlier), 200);
  EXPECT_LT(CentreErrorM(pose, truth), 1e-8);
  EXPECT_LT(RotationErrorRad(pose, truth), 1e-8);
}

TEST(PoseOptimizerTest, NoiseAndGrossOutliers) {
  const Eigen::Isometry3d truth = TruePose();
  DataSpec spec;
  spec.count = 500;
  spec.noise_sigmas = 1;
  spec.gross_fraction = 0.3;
  const Correspondences data = MakeCorrespondences(truth, spec, 2);
  const int gross = Count(data.gross), good = spec.count - gross;
  ASSERT_GT(gross, 120);
  std::mt19937 rng(12);
  Eigen::Isometry3d pose = Perturbed(truth, 0.05, 3, rng);
  std::vector<uint8_t> outlier;
  const int inliers = OptimizePose(data.observations, TestIntrinsics(), kBf, {}, &pose, &outlier);
  EXPECT_LT(CentreErrorM(pose, truth), 0.005);
  EXPECT_LT(RotationErrorRad(pose, truth), 0.1 * kPi / 180);
  int gross_flagged = 0, good_flagged = 0;
  for (int i = 0; i < spec.count; ++i)
    (data.gross[i] ? gross_flagged : good_flagged) += outlier[i];
  // Every gross keypoint is >= 20 px (>= 5.5 sigma at level 7) off; a good one exceeds the chi2
  // 95 % threshold with probability 5 %.
  EXPECT_EQ(gross_flagged, gross);
  EXPECT_LE(good_flagged, 0.1 * good);
  EXPECT_EQ(inliers, spec.count - Count(outlier));
}

TEST(PoseOptimizerTest, MonocularOnlyConverges) {
  const Eigen::Isometry3d truth = TruePose();
  DataSpec spec;
  spec.count = 100;
  spec.stereo_fraction = 0;
  const Correspondences data = MakeCorrespondences(truth, spec, 3);
  for (const PoseObservation& obs : data.observations)
    ASSERT_LT(obs.right_u, 0);
  std::mt19937 rng(13);
  Eigen::Isometry3d pose = Perturbed(truth, 0.05, 3, rng);
  std::vector<uint8_t> outlier;
  EXPECT_EQ(OptimizePose(data.observations, TestIntrinsics(), kBf, {}, &pose, &outlier), 100);
  EXPECT_LT(CentreErrorM(pose, truth), 1e-6);
  EXPECT_LT(RotationErrorRad(pose, truth), 1e-6);
}

TEST(PoseOptimizerTest, FewerThanThreeObservationsChangeNothing) {
  const Correspondences data = MakeCorrespondences(TruePose(), DataSpec{}, 4);
  const std::vector<PoseObservation> two(data.observations.begin(), data.observations.begin() + 2);
  std::mt19937 rng(14);
  const Eigen::Isometry3d start = Perturbed(TruePose(), 0.05, 3, rng);
  Eigen::Isometry3d pose = start;
  std::vector<uint8_t> outlier = {1, 1, 1, 1, 1};
  EXPECT_EQ(OptimizePose(two, TestIntrinsics(), kBf, {}, &pose, &outlier), 0);
  EXPECT_TRUE(pose.matrix() == start.matrix());
  EXPECT_EQ(outlier, std::vector<uint8_t>(2, 0));
}

TEST(PoseOptimizerTest, PointsBehindTheCameraAreOutliers) {
  const Eigen::Isometry3d truth = TruePose();
  DataSpec spec;
  spec.count = 100;
  Correspondences data = MakeCorrespondences(truth, spec, 5);
  // Mirror five points through the camera centre: behind it, yet projecting exactly onto their
  // keypoints (x/z unchanged), so without depth only the depth test can reject them.
  for (int i = 0; i < 5; ++i) {
    PoseObservation& obs = data.observations[10 * i];
    obs.point_in_world = truth.inverse() * (-(truth * obs.point_in_world));
    obs.right_u = -1;
  }
  std::mt19937 rng(15);
  Eigen::Isometry3d pose = Perturbed(truth, 0.05, 3, rng);
  std::vector<uint8_t> outlier;
  EXPECT_EQ(OptimizePose(data.observations, TestIntrinsics(), kBf, {}, &pose, &outlier), 95);
  for (int i = 0; i < spec.count; ++i)
    EXPECT_EQ(outlier[i], i % 10 == 0 && i < 50) << i;
  EXPECT_LT(CentreErrorM(pose, truth), 1e-6);
}

TEST(PoseOptimizerTest, StartAtTheTruthStaysThere) {
  // The kernel-free last round and the classification must not move an exact solution.
  const Eigen::Isometry3d truth = TruePose();
  const Correspondences data = MakeCorrespondences(truth, DataSpec{}, 6);
  Eigen::Isometry3d pose = truth;
  std::vector<uint8_t> outlier;
  EXPECT_EQ(OptimizePose(data.observations, TestIntrinsics(), kBf, {}, &pose, &outlier), 200);
  EXPECT_LT(CentreErrorM(pose, truth), 1e-9);
  EXPECT_LT(RotationErrorRad(pose, truth), 1e-9);
}

TEST(PoseOptimizerTest, BadInputThrows) {
  const Correspondences data = MakeCorrespondences(TruePose(), DataSpec{}, 7);
  Eigen::Isometry3d pose = TruePose();
  std::vector<uint8_t> outlier;
  try {
    OptimizePose(data.observations, TestIntrinsics(), 0, {}, &pose, &outlier);
    FAIL() << "bf = 0 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("pose optimisation: bf", 0), 0u) << e.what();
  }
  std::vector<PoseObservation> bad = data.observations;
  bad[3].inv_sigma2 = -1;
  try {
    OptimizePose(bad, TestIntrinsics(), kBf, {}, &pose, &outlier);
    FAIL() << "inv_sigma2 < 0 accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("pose optimisation: observation 3 ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace codedvo::odometry
