// Motion-only pose optimisation; see pose_optimizer.h.
//
// Residual of observation i at p = R X_i + t (the point in the camera frame):
//   r = (fx p_x/p_z + cx - u,  fy p_y/p_z + cy - v,  [fx p_x/p_z + cx - bf/p_z - u_R]),
// the bracketed row only where the keypoint has depth (right_u >= 0). chi2 = inv_sigma2 |r|^2 and
// the cost is sum rho(chi2) with g2o's Huber kernel on chi2 (delta^2 = the chi2 threshold, as
// ORB-SLAM2's Optimizer::PoseOptimization sets it). The pose is updated as g2o's VertexSE3Expmap,
// T <- Exp(xi) T with xi = (omega, upsilon), so dp/dxi = [-[p]x | I]. Each step solves the
// IRLS-weighted Gauss-Newton system (H + lambda I) xi = -g, w = rho'(chi2); lambda follows g2o's
// OptimizationAlgorithmLevenberg (initial tau max diag H, Nielsen's update, 10 trials per step).
// Unlike ORB-SLAM2, each round starts from the pose the previous one reached (ORB-SLAM2 resets
// the vertex to the prediction every round: it never writes the estimate back in between), and
// all rounds run whatever the number of observations (ORB-SLAM2 stops after the first with
// fewer than 10).
#include "odometry/pose_optimizer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"
#include "odometry/se3_update.h"

namespace codedvo::odometry {
namespace {

using Matrix36d = Eigen::Matrix<double, 3, 6>;

constexpr double kTau = 1e-5;   // g2o's initial lambda = tau * max diag(H).
constexpr int kMaxTrials = 10;  // g2o's LM: rejected steps before a step gives up.

// What one round optimises: the observations not excluded, with or without the kernel.
struct Round {
  const std::vector<PoseObservation>& observations;
  const Intrinsics& intrinsics;
  double bf;
  const PoseOptimizerOptions& options;
  const std::vector<uint8_t>& excluded;
  bool robust;
};

Eigen::Vector3d Residual(const PoseObservation& obs, const Eigen::Vector3d& p, const Intrinsics& in,
                         double bf) {
  return StereoResidual(obs.pixel, obs.right_u, p, in, bf);
}

double Chi2(const PoseObservation& obs, const Eigen::Vector3d& p, const Intrinsics& in, double bf) {
  return obs.inv_sigma2 * Residual(obs, p, in, bf).squaredNorm();
}

double Chi2Threshold(const PoseObservation& obs, const PoseOptimizerOptions& options) {
  return obs.right_u < 0 ? options.chi2_mono : options.chi2_stereo;
}

Cost EvaluateCost(const Round& round, const Eigen::Isometry3d& pose) {
  Cost cost;
  for (size_t i = 0; i < round.observations.size(); ++i) {
    if (round.excluded[i]) continue;
    const PoseObservation& obs = round.observations[i];
    const Eigen::Vector3d p = pose * obs.point_in_world;
    if (!(p.z() > 0)) {
      ++cost.behind;
      continue;
    }
    const double chi2 = Chi2(obs, p, round.intrinsics, round.bf);
    cost.value +=
        round.robust ? HuberCost(chi2, std::sqrt(Chi2Threshold(obs, round.options))) : chi2;
  }
  return cost;
}

struct NormalEquations {
  Matrix6d hessian = Matrix6d::Zero();
  Vector6d gradient = Vector6d::Zero();
  int used = 0;  // Observations that contributed.
};

NormalEquations Linearize(const Round& round, const Eigen::Isometry3d& pose) {
  NormalEquations eq;
  for (size_t i = 0; i < round.observations.size(); ++i) {
    if (round.excluded[i]) continue;
    const PoseObservation& obs = round.observations[i];
    const Eigen::Vector3d p = pose * obs.point_in_world;
    if (!(p.z() > 0)) continue;
    const Eigen::Vector3d r = Residual(obs, p, round.intrinsics, round.bf);
    const Eigen::Matrix3d jp = StereoResidualJacobian(obs.right_u, p, round.intrinsics, round.bf);
    Matrix36d j;
    j.leftCols<3>().noalias() = -jp * Skew(p);
    j.rightCols<3>() = jp;
    double weight = obs.inv_sigma2;
    if (round.robust)
      weight *= HuberWeight(obs.inv_sigma2 * r.squaredNorm(),
                            std::sqrt(Chi2Threshold(obs, round.options)));
    eq.hessian.noalias() += weight * j.transpose() * j;
    eq.gradient.noalias() += weight * j.transpose() * r;
    ++eq.used;
  }
  return eq;
}

// One LM step: retries with growing lambda until the cost drops. False when none of the
// kMaxTrials did (converged, or stuck): the round ends as g2o's does.
bool TryStep(const Round& round, const NormalEquations& eq, double* lambda, double* nu, Cost* cost,
             Eigen::Isometry3d* pose) {
  for (int trial = 0; trial < kMaxTrials; ++trial) {
    Matrix6d damped = eq.hessian;
    damped.diagonal().array() += *lambda;
    const Vector6d xi = damped.ldlt().solve(-eq.gradient);
    const double predicted = xi.dot(*lambda * xi - eq.gradient);  // Model decrease, >= 0.
    const Eigen::Isometry3d candidate = LeftUpdate(xi, *pose);
    const Cost next = EvaluateCost(round, candidate);
    const double rho = (cost->value - next.value) / predicted;
    if (predicted > 0 && rho > 0 && std::isfinite(next.value) && next.behind <= cost->behind) {
      *pose = candidate;
      *cost = next;
      *lambda *= std::max(1.0 / 3, std::min(2.0 / 3, 1 - std::pow(2 * rho - 1, 3)));
      *nu = 2;
      return true;
    }
    *lambda *= *nu;
    *nu *= 2;
  }
  return false;
}

void OptimizeRound(const Round& round, int iterations, Eigen::Isometry3d* pose) {
  Cost cost = EvaluateCost(round, *pose);
  double lambda = -1, nu = 2;
  for (int it = 0; it < iterations; ++it) {
    const NormalEquations eq = Linearize(round, *pose);
    if (eq.used == 0) return;
    // Reset per round, as g2o's optimize() does on each of ORB-SLAM2's calls.
    if (lambda < 0) lambda = kTau * eq.hessian.diagonal().maxCoeff();
    if (!TryStep(round, eq, &lambda, &nu, &cost, pose)) return;
  }
}

// Flags every observation (excluded ones too: they may come back) over its threshold or behind
// the camera at pose. Returns the number flagged.
int Classify(const std::vector<PoseObservation>& observations, const Intrinsics& intrinsics,
             double bf, const PoseOptimizerOptions& options, const Eigen::Isometry3d& pose,
             std::vector<uint8_t>* outlier) {
  int bad = 0;
  for (size_t i = 0; i < observations.size(); ++i) {
    const PoseObservation& obs = observations[i];
    const Eigen::Vector3d p = pose * obs.point_in_world;
    // Written so that a NaN chi2 counts as an outlier too.
    const bool out = !(p.z() > 0) || !(Chi2(obs, p, intrinsics, bf) <= Chi2Threshold(obs, options));
    (*outlier)[i] = out;
    bad += out;
  }
  return bad;
}

void Validate(const std::vector<PoseObservation>& observations, double bf,
              const PoseOptimizerOptions& options) {
  Ensure(std::isfinite(bf) && bf > 0,
         "pose optimisation: bf must be positive, got " + NumberText(bf));
  Ensure(options.rounds >= 1 && options.iterations >= 0,
         "pose optimisation: rounds must be >= 1 and iterations >= 0");
  for (size_t i = 0; i < observations.size(); ++i) {
    const double s2 = observations[i].inv_sigma2;
    // The message is built only for a bad observation (this runs for every tracked frame).
    if (!(std::isfinite(s2) && s2 > 0))
      throw Error("pose optimisation: observation " + std::to_string(i) + " has inv_sigma2 " +
                  NumberText(s2) + ", expected > 0");
  }
}

}  // namespace

int OptimizePose(const std::vector<PoseObservation>& observations, const Intrinsics& intrinsics,
                 double bf, const PoseOptimizerOptions& options, Eigen::Isometry3d* cam_from_world,
                 std::vector<uint8_t>* outlier) {
  Validate(observations, bf, options);
  // As ORB-SLAM2: every observation starts as an inlier, also when there are too few.
  outlier->assign(observations.size(), 0);
  if (observations.size() < 3) return 0;
  Eigen::Isometry3d pose = *cam_from_world;
  int bad = 0;
  for (int r = 0; r < options.rounds; ++r) {
    // ORB-SLAM2 drops the kernel after round 2 of 4: the last round is plain least squares
    // over the inliers.
    const Round round{observations, intrinsics, bf, options, *outlier, r + 1 < options.rounds};
    OptimizeRound(round, options.iterations, &pose);
    bad = Classify(observations, intrinsics, bf, options, pose, outlier);
  }
  *cam_from_world = pose;
  return static_cast<int>(observations.size()) - bad;
}

}  // namespace codedvo::odometry
