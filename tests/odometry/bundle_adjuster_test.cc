// AdjustBundle on seeded synthetic scenes (cameras along a path, points in front of them):
// exact data converges to the truth, noise with gross outliers (accuracy, flags, RMS), fixed
// cameras and weakly observed points, determinism, bad input, and the timing of a
// 10-camera / 3000-point / 15000-observation problem (printed, not asserted).
#include "odometry/bundle_adjuster.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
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
using testing::RandomDirection;
using testing::TestIntrinsics;

struct SceneSpec {
  int cameras = 5;
  int fixed = 2;  // The first `fixed` cameras are held.
  int points = 500;
  int window = 4;  // Consecutive cameras that see each point.
  double stereo_fraction = 0.8;
  double noise_sigmas = 0;  // Gaussian pixel noise, in units of the level's sigma.
  double gross_fraction = 0;
};

struct Scene {
  BundleProblem truth;         // True poses and points with the (noisy) observations.
  std::vector<uint8_t> gross;  // Per observation: keypoint moved 20-100 px off.
};

// Camera k 10 cm along x from camera k-1, turning 2 degrees about y (cam_from_world).
Eigen::Isometry3d PathPose(int k) {
  const Eigen::Isometry3d world_from_cam =
      MakePose(Eigen::Vector3d(0.01 * std::sin(k), 2 * kPi / 180 * k, 0),
               Eigen::Vector3d(0.1 * k, 0.02 * std::sin(k), 0.01 * k));
  return world_from_cam.inverse();
}

// One observation of point j by camera k with its noise and, maybe, a gross error.
BundleObservation Observe(const Scene& scene, int k, int j, const SceneSpec& spec,
                          std::mt19937& rng, bool* gross) {
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  const Eigen::Vector3d p = scene.truth.cam_from_world[k] * scene.truth.point_in_world[j];
  const Eigen::Vector2d px = TestIntrinsics().Project(p);
  const int level = static_cast<int>(unit(rng) * 8);
  const double sigma = std::pow(kScale, level);
  BundleObservation obs;
  obs.camera = k;
  obs.point = j;
  obs.inv_sigma2 = 1 / (sigma * sigma);
  obs.pixel = px + spec.noise_sigmas * sigma * Eigen::Vector2d(gauss(rng), gauss(rng));
  const bool stereo = unit(rng) < spec.stereo_fraction;
  const double right_u = px.x() - kBf / p.z() + spec.noise_sigmas * sigma * gauss(rng);
  *gross = unit(rng) < spec.gross_fraction;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  if (*gross) {
    const double angle = 2 * kPi * unit(rng);
    offset = (20 + 80 * unit(rng)) * Eigen::Vector2d(std::cos(angle), std::sin(angle));
  }
  obs.pixel += offset;
  if (stereo) obs.right_u = right_u + offset.x();  // A gross keypoint keeps its depth.
  return obs;
}

Scene MakeScene(const SceneSpec& spec, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  Scene scene;
  for (int k = 0; k < spec.cameras; ++k)
    scene.truth.cam_from_world.push_back(PathPose(k));
  scene.truth.fixed.assign(spec.cameras, 0);
  for (int k = 0; k < spec.fixed; ++k)
    scene.truth.fixed[k] = 1;
  const Intrinsics in = TestIntrinsics();
  for (int j = 0; j < spec.points; ++j) {
    const int first = static_cast<int>(unit(rng) * (spec.cameras - spec.window + 1));
    // In front of the middle camera of its window, 2-6 m away.
    const Eigen::Isometry3d& anchor = scene.truth.cam_from_world[first + spec.window / 2];
    const Eigen::Vector3d p = in.BackProject(40 + unit(rng) * (in.width - 81),
                                             40 + unit(rng) * (in.height - 81), 2 + 4 * unit(rng));
    scene.truth.point_in_world.push_back(anchor.inverse() * p);
    for (int k = first; k < first + spec.window; ++k) {
      bool gross = false;
      scene.truth.observations.push_back(Observe(scene, k, j, spec, rng, &gross));
      scene.gross.push_back(gross);
    }
  }
  return scene;
}

// The truth with the free cameras moved by `metres` / turned by `degrees` and every point moved
// by `point_metres`, in seeded random directions.
BundleProblem Perturbed(const BundleProblem& truth, double metres, double degrees,
                        double point_metres, uint32_t seed) {
  std::mt19937 rng(seed);
  BundleProblem problem = truth;
  for (size_t k = 0; k < problem.cam_from_world.size(); ++k) {
    if (problem.fixed[k]) continue;
    problem.cam_from_world[k] = testing::Perturbed(problem.cam_from_world[k], metres, degrees, rng);
  }
  for (Eigen::Vector3d& x : problem.point_in_world)
    x += point_metres * RandomDirection(rng);
  return problem;
}

struct Errors {
  double rotation_rad = 0, centre_m = 0, point_m = 0;  // Maxima over free cameras / points.
};

Errors MaxErrors(const BundleProblem& a, const BundleProblem& b) {
  Errors e;
  for (size_t k = 0; k < a.cam_from_world.size(); ++k) {
    const Eigen::Isometry3d &ta = a.cam_from_world[k], &tb = b.cam_from_world[k];
    e.rotation_rad =
        std::max(e.rotation_rad, Eigen::AngleAxisd(ta.linear().transpose() * tb.linear()).angle());
    e.centre_m =
        std::max(e.centre_m, (ta.inverse().translation() - tb.inverse().translation()).norm());
  }
  for (size_t j = 0; j < a.point_in_world.size(); ++j)
    e.point_m = std::max(e.point_m, (a.point_in_world[j] - b.point_in_world[j]).norm());
  return e;
}

// Whitened residual of an observation: sqrt(inv_sigma2) (prediction - keypoint), 2 or 3 rows.
Eigen::VectorXd Whitened(const BundleProblem& problem, const BundleObservation& obs) {
  const Eigen::Vector3d p = problem.cam_from_world[obs.camera] * problem.point_in_world[obs.point];
  const Eigen::Vector2d px = TestIntrinsics().Project(p);
  Eigen::VectorXd r(obs.right_u < 0 ? 2 : 3);
  r.head<2>() = px - obs.pixel;
  if (obs.right_u >= 0) r(2) = px.x() - kBf / p.z() - obs.right_u;
  return std::sqrt(obs.inv_sigma2) * r;
}

int Count(const std::vector<uint8_t>& flags) {
  int n = 0;
  for (uint8_t f : flags)
    n += f != 0;
  return n;
}

// The minimum over the good observations alone (gross ones removed), from the truth with many
// steps: what a perfectly robust adjustment would give. Its distance to the truth is the noise's.
// The optimum over the observations of the scene that `dropped` does not flag, from the truth.
BundleProblem OptimumWithout(const Scene& scene, const std::vector<uint8_t>& dropped) {
  BundleProblem clean = scene.truth;
  clean.observations.clear();
  for (size_t i = 0; i < dropped.size(); ++i)
    if (!dropped[i]) clean.observations.push_back(scene.truth.observations[i]);
  BundleOptions many;
  many.iterations = 30;
  many.refine_iterations = 30;
  many.chi2_mono = many.chi2_stereo = 1e12;  // Keep every one: the same set, plain squares.
  AdjustBundle(&clean, TestIntrinsics(), kBf, many);
  return clean;
}

bool SameBytes(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return std::memcmp(a.matrix().data(), b.matrix().data(), 16 * sizeof(double)) == 0;
}

TEST(BundleAdjusterTest, ExactDataConvergesToTheTruth) {
  const Scene scene = MakeScene(SceneSpec{}, 1);
  BundleProblem problem = Perturbed(scene.truth, 0.02, 1, 0.02, 101);
  const Errors before = MaxErrors(problem, scene.truth);
  ASSERT_GT(before.centre_m, 0.015);
  ASSERT_GT(before.point_m, 0.019);
  const std::vector<uint8_t> outlier = AdjustBundle(&problem, TestIntrinsics(), kBf, {});
  ASSERT_EQ(outlier.size(), scene.truth.observations.size());
  EXPECT_EQ(Count(outlier), 0);
  const Errors after = MaxErrors(problem, scene.truth);
  EXPECT_LT(after.rotation_rad, 1e-5);
  EXPECT_LT(after.centre_m, 1e-5);
  EXPECT_LT(after.point_m, 1e-5);
}

TEST(BundleAdjusterTest, NoiseAndGrossOutliers) {
  SceneSpec spec;
  spec.noise_sigmas = 1;
  spec.gross_fraction = 0.1;
  const Scene scene = MakeScene(spec, 2);
  BundleProblem problem = Perturbed(scene.truth, 0.02, 1, 0.02, 102);
  const std::vector<uint8_t> outlier = AdjustBundle(&problem, TestIntrinsics(), kBf, {});
  int gross = 0, gross_flagged = 0, good_flagged = 0, dims = 0;
  double sum2 = 0;
  for (size_t i = 0; i < outlier.size(); ++i) {
    gross += scene.gross[i];
    (scene.gross[i] ? gross_flagged : good_flagged) += outlier[i];
    if (outlier[i]) continue;
    const Eigen::VectorXd r = Whitened(problem, problem.observations[i]);
    sum2 += r.squaredNorm();
    dims += static_cast<int>(r.size());
  }
  const int good = static_cast<int>(outlier.size()) - gross;
  ASSERT_GT(gross, 150);
  EXPECT_GE(gross_flagged, 0.98 * gross);
  // A good observation is over the chi2 95 % threshold with probability 5 %; a point with a
  // gross one is pulled by it during the Huber steps, which flags a few more (ORB-SLAM2 alike).
  EXPECT_LE(good_flagged, 0.08 * good);
  // Unit-sigma noise; the inliers, cut at chi2 95 %, less the fitted degrees of freedom, have
  // an RMS a little under 1.
  const double rms = std::sqrt(sum2 / dims);
  std::printf("[ bundle   ] noisy: inlier RMS %.3f sigma, %d/%d gross and %d/%d good flagged\n",
              rms, gross_flagged, gross, good_flagged, good);
  EXPECT_GT(rms, 0.75);
  EXPECT_LT(rms, 1.0);
  // 1-sigma noise on 2-6 m stereo depths from a 3.8 cm baseline leaves ~7 mm / 0.1 degree
  // between the optimum and the truth (10x less noise gives 10x less); the outliers may add
  // little to that.
  const Errors to_truth = MaxErrors(problem, scene.truth);
  EXPECT_LT(to_truth.centre_m, 0.01);
  EXPECT_LT(to_truth.rotation_rad, 0.2 * kPi / 180);
  // The gross outliers left no bias: the estimate is close to the least-squares optimum of the
  // observations it kept. (Against the optimum without the gross outliers it was 2.5 mm off with
  // g++ and 7 mm with clang: each drops its own 6-7 % of the good observations, and rounding
  // decides which.)
  const Errors to_kept = MaxErrors(problem, OptimumWithout(scene, outlier));
  std::printf(
      "[ bundle   ] noisy: %.2f mm / %.3f deg from the truth, %.3f mm / %.4f deg from the "
      "optimum of its inliers\n",
      1e3 * to_truth.centre_m, to_truth.rotation_rad * 180 / kPi, 1e3 * to_kept.centre_m,
      to_kept.rotation_rad * 180 / kPi);
  // 5 + 10 steps end 1-2 mm / 0.015 degrees short of that optimum (g++ and clang alike); a gross
  // outlier left in would pull it by centimetres.
  EXPECT_LT(to_kept.centre_m, 0.003);
  EXPECT_LT(to_kept.rotation_rad, 0.025 * kPi / 180);
}

TEST(BundleAdjusterTest, RepeatedObservationsInOneCamera) {
  // Two keypoints of one point in one camera (a duplicate match) give the reduced system's
  // diagonal block two cross terms; exact data still converges to the truth.
  Scene scene = MakeScene(SceneSpec{}, 9);
  const size_t count = scene.truth.observations.size();
  for (size_t i = 0; i < count; i += 3) {
    BundleObservation repeated = scene.truth.observations[i];
    repeated.right_u = -1;  // The second keypoint without depth.
    scene.truth.observations.push_back(repeated);
  }
  BundleProblem problem = Perturbed(scene.truth, 0.02, 1, 0.02, 109);
  EXPECT_EQ(Count(AdjustBundle(&problem, TestIntrinsics(), kBf, {})), 0);
  const Errors after = MaxErrors(problem, scene.truth);
  EXPECT_LT(after.rotation_rad, 1e-5);
  EXPECT_LT(after.centre_m, 1e-5);
  EXPECT_LT(after.point_m, 1e-5);
}

TEST(BundleAdjusterTest, FixedCamerasAndWeaklyObservedPoints) {
  Scene scene = MakeScene(SceneSpec{}, 3);
  BundleProblem& truth = scene.truth;
  const Intrinsics in = TestIntrinsics();
  // Point a: stereo keypoint in fixed camera 0 only (3 residuals fix it); point b: a keypoint
  // without depth in fixed camera 1 only (free along its ray); point c: no observation.
  const int a = static_cast<int>(truth.point_in_world.size());
  truth.point_in_world.push_back(truth.cam_from_world[0].inverse() * in.BackProject(100, 80, 3));
  truth.point_in_world.push_back(truth.cam_from_world[1].inverse() * in.BackProject(500, 400, 4));
  truth.point_in_world.push_back(Eigen::Vector3d(0.3, 0.2, 5));
  BundleObservation obs_a{0, a, Eigen::Vector2d(100, 80), 100 - kBf / 3, 1.0};
  BundleObservation obs_b{1, a + 1, Eigen::Vector2d(500, 400), -1.0, 1.0};
  truth.observations.push_back(obs_a);
  truth.observations.push_back(obs_b);
  BundleProblem problem = Perturbed(truth, 0.02, 1, 0.01, 103);
  const BundleProblem start = problem;
  const std::vector<uint8_t> outlier = AdjustBundle(&problem, in, kBf, {});
  EXPECT_EQ(Count(outlier), 0);
  for (int k = 0; k < 2; ++k)
    EXPECT_TRUE(SameBytes(problem.cam_from_world[k], start.cam_from_world[k]));
  for (int k = 2; k < 5; ++k)
    EXPECT_FALSE(SameBytes(problem.cam_from_world[k], start.cam_from_world[k]));
  EXPECT_LT((problem.point_in_world[a] - truth.point_in_world[a]).norm(), 1e-6);
  // Point b comes back onto its ray (zero residual) without wandering off along it.
  const Eigen::Vector3d pb = problem.cam_from_world[1] * problem.point_in_world[a + 1];
  EXPECT_TRUE(pb.allFinite());
  EXPECT_LT((in.Project(pb) - obs_b.pixel).norm(), 1e-6);
  EXPECT_LT((problem.point_in_world[a + 1] - start.point_in_world[a + 1]).norm(), 0.011);
  EXPECT_EQ(problem.point_in_world[a + 2], start.point_in_world[a + 2]);
  for (const Eigen::Vector3d& x : problem.point_in_world)
    ASSERT_TRUE(x.allFinite());
}

TEST(BundleAdjusterTest, AllCamerasFixedAdjustsOnlyThePoints) {
  SceneSpec spec;
  spec.fixed = spec.cameras;
  const Scene scene = MakeScene(spec, 4);
  BundleProblem problem = Perturbed(scene.truth, 0, 0, 0.02, 104);
  AdjustBundle(&problem, TestIntrinsics(), kBf, {});
  for (size_t k = 0; k < problem.cam_from_world.size(); ++k)
    EXPECT_TRUE(SameBytes(problem.cam_from_world[k], scene.truth.cam_from_world[k]));
  EXPECT_LT(MaxErrors(problem, scene.truth).point_m, 1e-6);
}

TEST(BundleAdjusterTest, OutliersOfOnePointAllDroppedLeaveItFinite) {
  SceneSpec spec;
  spec.noise_sigmas = 1;
  Scene scene = MakeScene(spec, 5);
  // The keypoints of point 0 are 60 px off, alternately left and right (no point fits them):
  // after the robust steps all its observations are dropped, and the point (no residual left)
  // must not break the refinement.
  double offset = 60;
  for (size_t i = 0; i < scene.truth.observations.size(); ++i) {
    BundleObservation& obs = scene.truth.observations[i];
    if (obs.point != 0) continue;
    obs.pixel.x() += offset;
    if (obs.right_u >= 0) obs.right_u += offset;
    offset = -offset;
  }
  BundleProblem problem = Perturbed(scene.truth, 0.02, 1, 0.02, 105);
  const std::vector<uint8_t> outlier = AdjustBundle(&problem, TestIntrinsics(), kBf, {});
  for (size_t i = 0; i < outlier.size(); ++i) {
    if (problem.observations[i].point != 0) continue;
    EXPECT_EQ(outlier[i], 1) << i;
  }
  for (const Eigen::Vector3d& x : problem.point_in_world)
    ASSERT_TRUE(x.allFinite());
  const Errors to_truth = MaxErrors(problem, scene.truth);
  EXPECT_LT(to_truth.centre_m, 0.01);
  EXPECT_LT(to_truth.rotation_rad, 0.2 * kPi / 180);
}

TEST(BundleAdjusterTest, Deterministic) {
  SceneSpec spec;
  spec.noise_sigmas = 1;
  spec.gross_fraction = 0.1;
  const Scene scene = MakeScene(spec, 6);
  BundleProblem first = Perturbed(scene.truth, 0.02, 1, 0.02, 106);
  BundleProblem second = first;
  const std::vector<uint8_t> flags_first = AdjustBundle(&first, TestIntrinsics(), kBf, {});
  const std::vector<uint8_t> flags_second = AdjustBundle(&second, TestIntrinsics(), kBf, {});
  EXPECT_EQ(flags_first, flags_second);
  for (size_t k = 0; k < first.cam_from_world.size(); ++k)
    EXPECT_TRUE(SameBytes(first.cam_from_world[k], second.cam_from_world[k])) << k;
  ASSERT_EQ(first.point_in_world.size(), second.point_in_world.size());
  EXPECT_EQ(std::memcmp(first.point_in_world.data(), second.point_in_world.data(),
                        first.point_in_world.size() * sizeof(Eigen::Vector3d)),
            0);
}

// The message of the Error that AdjustBundle throws for problem, "" when none.
std::string ErrorOf(BundleProblem problem) {
  try {
    AdjustBundle(&problem, TestIntrinsics(), kBf, {});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BundleAdjusterTest, BadIndicesThrow) {
  SceneSpec spec;
  spec.points = 20;
  const Scene scene = MakeScene(spec, 7);
  BundleProblem problem = scene.truth;
  problem.observations[7].camera = 5;
  EXPECT_EQ(ErrorOf(problem), "bundle adjustment: observation 7 has camera 5, out of range [0, 5)");
  problem = scene.truth;
  problem.observations[12].point = -1;
  EXPECT_EQ(ErrorOf(problem),
            "bundle adjustment: observation 12 has point -1, out of range [0, 20)");
  problem = scene.truth;
  problem.observations[3].point = 20;
  EXPECT_EQ(ErrorOf(problem).rfind("bundle adjustment: observation 3 has point 20", 0), 0u);
  problem = scene.truth;
  problem.fixed.pop_back();
  EXPECT_EQ(ErrorOf(problem), "bundle adjustment: fixed has 4 flags for 5 cameras");
  EXPECT_EQ(ErrorOf(scene.truth), "");
}

TEST(BundleAdjusterTest, TimingTenCamerasThreeThousandPoints) {
  SceneSpec spec;
  spec.cameras = 10;
  spec.points = 3000;
  spec.window = 5;
  spec.noise_sigmas = 1;
  spec.gross_fraction = 0.05;
  const Scene scene = MakeScene(spec, 8);
  ASSERT_EQ(scene.truth.observations.size(), 15000u);
  BundleProblem problem = Perturbed(scene.truth, 0.02, 1, 0.02, 108);
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const std::vector<uint8_t> outlier = AdjustBundle(&problem, TestIntrinsics(), kBf, {});
  const double cpu_ms = 1e3 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "[ bundle   ] 10 cameras (2 fixed), 3000 points, 15000 observations, 5 + 10 "
      "iterations: %.1f ms wall, %.1f ms CPU\n",
      ms, cpu_ms);
  const Errors to_truth = MaxErrors(problem, scene.truth);
  EXPECT_LT(to_truth.centre_m, 0.01);
  EXPECT_LT(to_truth.rotation_rad, 0.2 * kPi / 180);
  EXPECT_LE(Count(outlier), 0.05 * 15000 + 0.08 * 15000);
}

}  // namespace
}  // namespace codedvo::odometry
