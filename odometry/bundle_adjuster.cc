// Local bundle adjustment; see bundle_adjuster.h.
//
// Residual of observation i (camera k, point j) at p = R_k X_j + t_k:
//   r = (fx p_x/p_z + cx - u,  fy p_y/p_z + cy - v,  [fx p_x/p_z + cx - bf/p_z - u_R]),
// chi2 = inv_sigma2 |r|^2, cost sum rho(chi2) with g2o's Huber kernel on chi2 (delta^2 = the chi2
// threshold, as ORB-SLAM2's Optimizer::LocalBundleAdjustment). Cameras update as g2o's
// VertexSE3Expmap, T_k <- Exp(xi) T_k, xi = (omega, upsilon): dp/dxi = [-[p]x | I], dp/dX = R_k.
// With IRLS weights w = rho'(chi2) the damped normal equations are
//   [A + lambda D_A, W; W^T, V + lambda D_V] [dc; dx] = -[g_c; g_x]   (D = diag of A, V),
// solved by the Schur complement over the points (Triggs et al., "Bundle Adjustment - A Modern
// Synthesis", 2000, section 6.1; Hartley and Zisserman, A6.3), V* = V + lambda D_V:
//   (A + lambda D_A - W V*^-1 W^T) dc = -g_c + W V*^-1 g_x,
//   dx_j = V*_j^-1 (-g_x,j - sum_k W_kj^T dc_k).
// lambda: accept a step when the cost drops, Nielsen's update (as g2o's
// OptimizationAlgorithmLevenberg), but Marquardt's diagonal damping (as Ceres) instead of g2o's
// lambda I: a point's depth curvature is 1e4-1e5 times below a camera's translation curvature,
// so g2o's lambda = 1e-5 max diag(H) all but freezes the depths, and 5 + 10 steps end short of
// the minimum (10 cameras / 3000 points, noisy: refined cost 26111 against 25857). A phase
// stops early once a step gains under 1e-6 of the cost (Ceres' function tolerance).
#include "odometry/bundle_adjuster.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Cholesky>

#include "core/error.h"
#include "odometry/se3_update.h"

namespace codedvo::odometry {
namespace {

using Matrix63d = Eigen::Matrix<double, 6, 3>;

constexpr double kInitialLambda = 1e-4;  // Ceres' default (initial trust region radius 1e4).
// Floor of the damping diagonal (Ceres' min_lm_diagonal): a parameter without curvature still
// gets a positive-definite block.
constexpr double kMinDiagonal = 1e-6;
constexpr double kFunctionTolerance = 1e-6;  // Relative cost decrease of a converged step.
constexpr int kMaxTrials = 10;               // g2o's LM: rejected steps before a step gives up.

// The LM over one problem; the phases of AdjustBundle call Optimize with their settings.
class BundleSolver {
 public:
  BundleSolver(BundleProblem* problem, const Intrinsics& intrinsics, double bf,
               const BundleOptions& options);
  // Up to `iterations` LM steps over the observations not excluded.
  void Optimize(int iterations, bool robust);
  // 1 per observation over its threshold or behind its camera at the current estimate.
  std::vector<uint8_t> Outliers() const;
  void Exclude(const std::vector<uint8_t>& excluded) { excluded_ = excluded; }

 private:
  void BuildLayout();
  double Threshold(const BundleObservation& obs) const;
  Eigen::Vector3d Residual(const BundleObservation& obs, const Eigen::Vector3d& p) const;
  Cost EvaluateCost(const std::vector<Eigen::Isometry3d>& cams,
                    const std::vector<Eigen::Vector3d>& points) const;
  void Linearize();
  void Accumulate(int index, const Eigen::Vector3d& p);
  bool TryStep(double* lambda, double* nu, Cost* cost);
  void ReduceCameras(double lambda);
  bool GatherPoint(int point);
  void ReducePoint(int point, double lambda);
  int SlotOf(int observation) const { return slot_[problem_->observations[observation].camera]; }
  double SolveStep(double lambda);
  void MakeCandidate();

  BundleProblem* problem_;
  const Intrinsics& intrinsics_;
  const double bf_;
  const BundleOptions options_;
  bool robust_ = true;
  std::vector<uint8_t> excluded_;
  std::vector<int> slot_;  // Camera -> index among the free ones, -1 when fixed.
  int free_count_ = 0;
  std::vector<int> point_begin_, point_observations_;  // Observations grouped by point (CSR).
  // Normal equations at the current estimate.
  std::vector<Matrix6d> camera_hessian_;
  std::vector<Vector6d> camera_gradient_;
  std::vector<Eigen::Matrix3d> point_hessian_;
  std::vector<Eigen::Vector3d> point_gradient_;
  std::vector<Matrix63d> coupling_;  // W block of each linearised observation with a free camera.
  std::vector<uint8_t> linearized_;  // Observation contributes to the normal equations.
  int linearized_count_ = 0;
  // Damped reduced system, its scratch, and the step.
  std::vector<Matrix6d> reduced_blocks_;  // Block (ka, kb) at ka * free_count_ + kb, ka <= kb.
  Eigen::MatrixXd reduced_;
  Eigen::VectorXd reduced_rhs_, camera_step_;
  std::vector<Eigen::Matrix3d> point_inverse_;
  std::vector<uint8_t> point_solved_;
  std::vector<int> scratch_observations_;
  std::vector<Matrix63d> scratch_products_;
  std::vector<Eigen::Vector3d> point_step_;
  std::vector<Eigen::Isometry3d> candidate_cams_;
  std::vector<Eigen::Vector3d> candidate_points_;
};

BundleSolver::BundleSolver(BundleProblem* problem, const Intrinsics& intrinsics, double bf,
                           const BundleOptions& options)
    : problem_(problem), intrinsics_(intrinsics), bf_(bf), options_(options) {
  excluded_.assign(problem->observations.size(), 0);
  BuildLayout();
  const size_t points = problem->point_in_world.size();
  camera_hessian_.resize(free_count_);
  camera_gradient_.resize(free_count_);
  point_hessian_.resize(points);
  point_gradient_.resize(points);
  point_inverse_.resize(points);
  point_solved_.resize(points);
  point_step_.resize(points);
  coupling_.resize(problem->observations.size());
  linearized_.resize(problem->observations.size());
  reduced_blocks_.resize(free_count_ * free_count_);
  reduced_.setZero(6 * free_count_, 6 * free_count_);
  reduced_rhs_.resize(6 * free_count_);
}

void BundleSolver::BuildLayout() {
  slot_.assign(problem_->cam_from_world.size(), -1);
  for (size_t k = 0; k < slot_.size(); ++k)
    if (!problem_->fixed[k]) slot_[k] = free_count_++;
  // Counting sort by point, stable: each point's observations stay in input order, so the sums
  // (and the result bytes) do not depend on anything but the input.
  const std::vector<BundleObservation>& observations = problem_->observations;
  point_begin_.assign(problem_->point_in_world.size() + 1, 0);
  for (const BundleObservation& obs : observations)
    ++point_begin_[obs.point + 1];
  for (size_t j = 1; j < point_begin_.size(); ++j)
    point_begin_[j] += point_begin_[j - 1];
  std::vector<int> fill(point_begin_.begin(), point_begin_.end() - 1);
  point_observations_.resize(observations.size());
  for (size_t i = 0; i < observations.size(); ++i)
    point_observations_[fill[observations[i].point]++] = static_cast<int>(i);
}

double BundleSolver::Threshold(const BundleObservation& obs) const {
  return obs.right_u < 0 ? options_.chi2_mono : options_.chi2_stereo;
}

Eigen::Vector3d BundleSolver::Residual(const BundleObservation& obs,
                                       const Eigen::Vector3d& p) const {
  return StereoResidual(obs.pixel, obs.right_u, p, intrinsics_, bf_);
}

Cost BundleSolver::EvaluateCost(const std::vector<Eigen::Isometry3d>& cams,
                                const std::vector<Eigen::Vector3d>& points) const {
  Cost cost;
  for (size_t i = 0; i < problem_->observations.size(); ++i) {
    if (excluded_[i]) continue;
    const BundleObservation& obs = problem_->observations[i];
    const Eigen::Vector3d p = cams[obs.camera] * points[obs.point];
    if (!(p.z() > 0)) {
      ++cost.behind;
      continue;
    }
    const double chi2 = obs.inv_sigma2 * Residual(obs, p).squaredNorm();
    cost.value += robust_ ? HuberCost(chi2, std::sqrt(Threshold(obs))) : chi2;
  }
  return cost;
}

std::vector<uint8_t> BundleSolver::Outliers() const {
  std::vector<uint8_t> outlier(problem_->observations.size());
  for (size_t i = 0; i < outlier.size(); ++i) {
    const BundleObservation& obs = problem_->observations[i];
    const Eigen::Vector3d p =
        problem_->cam_from_world[obs.camera] * problem_->point_in_world[obs.point];
    // Written so that a NaN chi2 counts as an outlier too.
    outlier[i] =
        !(p.z() > 0) || !(obs.inv_sigma2 * Residual(obs, p).squaredNorm() <= Threshold(obs));
  }
  return outlier;
}

void BundleSolver::Linearize() {
  for (Matrix6d& h : camera_hessian_)
    h.setZero();
  for (Vector6d& g : camera_gradient_)
    g.setZero();
  for (Eigen::Matrix3d& h : point_hessian_)
    h.setZero();
  for (Eigen::Vector3d& g : point_gradient_)
    g.setZero();
  linearized_count_ = 0;
  for (size_t i = 0; i < problem_->observations.size(); ++i) {
    linearized_[i] = 0;
    if (excluded_[i]) continue;
    const BundleObservation& obs = problem_->observations[i];
    const Eigen::Vector3d p =
        problem_->cam_from_world[obs.camera] * problem_->point_in_world[obs.point];
    if (!(p.z() > 0)) continue;  // No linearisation behind the camera; EvaluateCost counts it.
    Accumulate(static_cast<int>(i), p);
    linearized_[i] = 1;
    ++linearized_count_;
  }
}

// Adds observation `index` (camera-frame point p) to the normal equations. With J_p = dr/dp,
// M = w J_p^T J_p and q = w J_p^T r, the blocks are G^T M G, G^T q (camera, G = [-[p]x | I]),
// R^T M R, R^T q (point) and G^T M R (coupling): the 3x6 Jacobian is never formed, which halves
// the cost of the linearisation.
void BundleSolver::Accumulate(int index, const Eigen::Vector3d& p) {
  const BundleObservation& obs = problem_->observations[index];
  const Eigen::Vector3d r = Residual(obs, p);
  const Eigen::Matrix3d jp = StereoResidualJacobian(obs.right_u, p, intrinsics_, bf_);
  double weight = obs.inv_sigma2;
  if (robust_) weight *= HuberWeight(obs.inv_sigma2 * r.squaredNorm(), std::sqrt(Threshold(obs)));
  const Eigen::Matrix3d m = weight * (jp.transpose() * jp);
  const Eigen::Vector3d q = weight * (jp.transpose() * r);
  const Eigen::Matrix3d rot = problem_->cam_from_world[obs.camera].linear();
  const Eigen::Matrix3d mr = m * rot;
  point_hessian_[obs.point].noalias() += rot.transpose() * mr;
  point_gradient_[obs.point].noalias() += rot.transpose() * q;
  const int slot = slot_[obs.camera];
  if (slot < 0) return;
  const Eigen::Matrix3d s = Skew(p);
  const Eigen::Matrix3d sm = s * m;  // (-[p]x)^T M.
  Matrix6d& h = camera_hessian_[slot];
  h.topLeftCorner<3, 3>().noalias() -= sm * s;
  h.topRightCorner<3, 3>() += sm;
  h.bottomLeftCorner<3, 3>() += sm.transpose();
  h.bottomRightCorner<3, 3>() += m;
  camera_gradient_[slot].head<3>() += p.cross(q);
  camera_gradient_[slot].tail<3>() += q;
  coupling_[index].topRows<3>().noalias() = sm * rot;
  coupling_[index].bottomRows<3>() = mr;
}

// reduced_ = A + lambda D_A - W V*^-1 W^T (upper block triangle), reduced_rhs_ its right-hand
// side; keeps each point's V*^-1 for the back-substitution.
void BundleSolver::ReduceCameras(double lambda) {
  for (Matrix6d& block : reduced_blocks_)
    block.setZero();
  for (int k = 0; k < free_count_; ++k) {
    reduced_blocks_[k * free_count_ + k] = camera_hessian_[k];
    reduced_blocks_[k * free_count_ + k].diagonal() +=
        lambda * camera_hessian_[k].diagonal().cwiseMax(kMinDiagonal);
    reduced_rhs_.segment<6>(6 * k) = -camera_gradient_[k];
  }
  for (size_t j = 0; j < point_hessian_.size(); ++j)
    ReducePoint(static_cast<int>(j), lambda);
  for (int ka = 0; ka < free_count_; ++ka)
    for (int kb = ka; kb < free_count_; ++kb)
      reduced_.block<6, 6>(6 * ka, 6 * kb) = reduced_blocks_[ka * free_count_ + kb];
}

// Lists in scratch_observations_ the linearised observations of `point` in free cameras, by
// slot (stable), so that pairs b >= a land in the upper block triangle. False when the point
// has no linearised observation at all (V = 0: it stays put and couples nothing).
bool BundleSolver::GatherPoint(int point) {
  scratch_observations_.clear();
  bool seen = false;
  for (int n = point_begin_[point]; n < point_begin_[point + 1]; ++n) {
    const int i = point_observations_[n];
    if (!linearized_[i]) continue;
    seen = true;
    if (SlotOf(i) < 0) continue;
    scratch_observations_.push_back(i);
    for (size_t at = scratch_observations_.size() - 1;
         at > 0 && SlotOf(scratch_observations_[at - 1]) > SlotOf(i); --at)
      std::swap(scratch_observations_[at], scratch_observations_[at - 1]);
  }
  return seen;
}

void BundleSolver::ReducePoint(int point, double lambda) {
  point_solved_[point] = 0;
  if (!GatherPoint(point)) return;
  Eigen::Matrix3d damped = point_hessian_[point];
  damped.diagonal() += lambda * point_hessian_[point].diagonal().cwiseMax(kMinDiagonal);
  const Eigen::LLT<Eigen::Matrix3d> llt(damped);
  if (llt.info() != Eigen::Success) return;
  point_inverse_[point] = llt.solve(Eigen::Matrix3d::Identity());
  point_solved_[point] = 1;
  scratch_products_.resize(scratch_observations_.size());
  for (size_t a = 0; a < scratch_observations_.size(); ++a) {
    const int ia = scratch_observations_[a];
    const int ka = SlotOf(ia);
    scratch_products_[a].noalias() = coupling_[ia] * point_inverse_[point];
    reduced_rhs_.segment<6>(6 * ka).noalias() += scratch_products_[a] * point_gradient_[point];
    for (size_t b = a; b < scratch_observations_.size(); ++b) {
      const int ib = scratch_observations_[b];
      const int kb = SlotOf(ib);
      Matrix6d& block = reduced_blocks_[ka * free_count_ + kb];
      // Block (ka, kb) -= Y_a W_b^T; (kb, ka) is its transpose, implied by LDLT<Upper>. Two
      // observations of the point in one camera give Y_a W_b^T + Y_b W_a^T there.
      if (ka != kb || a == b) {
        block.noalias() -= scratch_products_[a] * coupling_[ib].transpose();
      } else {
        const Matrix6d m = scratch_products_[a] * coupling_[ib].transpose();
        block -= m + m.transpose();
      }
    }
  }
}

// Solves the damped system for camera_step_ and point_step_; returns the model decrease
// dx^T (lambda D dx - g) (> 0 unless the step vanished).
double BundleSolver::SolveStep(double lambda) {
  ReduceCameras(lambda);
  camera_step_.setZero(6 * free_count_);
  if (free_count_ > 0)
    camera_step_ = Eigen::LDLT<Eigen::MatrixXd, Eigen::Upper>(reduced_).solve(reduced_rhs_);
  double predicted = 0;
  for (int k = 0; k < free_count_; ++k) {
    const Vector6d step = camera_step_.segment<6>(6 * k);
    const Vector6d damping = lambda * camera_hessian_[k].diagonal().cwiseMax(kMinDiagonal);
    predicted += step.dot(damping.cwiseProduct(step) - camera_gradient_[k]);
  }
  for (size_t j = 0; j < point_step_.size(); ++j) {
    point_step_[j].setZero();
    if (!point_solved_[j]) continue;
    Eigen::Vector3d rhs = -point_gradient_[j];
    for (int n = point_begin_[j]; n < point_begin_[j + 1]; ++n) {
      const int i = point_observations_[n];
      const int k = SlotOf(i);
      if (linearized_[i] && k >= 0)
        rhs.noalias() -= coupling_[i].transpose() * camera_step_.segment<6>(6 * k);
    }
    point_step_[j].noalias() = point_inverse_[j] * rhs;
    const Eigen::Vector3d damping = lambda * point_hessian_[j].diagonal().cwiseMax(kMinDiagonal);
    predicted += point_step_[j].dot(damping.cwiseProduct(point_step_[j]) - point_gradient_[j]);
  }
  return predicted;
}

void BundleSolver::MakeCandidate() {
  candidate_cams_ = problem_->cam_from_world;
  for (size_t k = 0; k < slot_.size(); ++k)
    if (slot_[k] >= 0)
      candidate_cams_[k] = LeftUpdate(camera_step_.segment<6>(6 * slot_[k]), candidate_cams_[k]);
  candidate_points_ = problem_->point_in_world;
  for (size_t j = 0; j < candidate_points_.size(); ++j)
    candidate_points_[j] += point_step_[j];
}

// One LM step: retries with growing lambda until the cost drops. False when none of the
// kMaxTrials did (converged, or stuck): the phase ends as g2o's optimize() does.
bool BundleSolver::TryStep(double* lambda, double* nu, Cost* cost) {
  for (int trial = 0; trial < kMaxTrials; ++trial) {
    const double predicted = SolveStep(*lambda);
    MakeCandidate();
    const Cost next = EvaluateCost(candidate_cams_, candidate_points_);
    const double rho = (cost->value - next.value) / predicted;
    if (predicted > 0 && rho > 0 && std::isfinite(next.value) && next.behind <= cost->behind) {
      problem_->cam_from_world.swap(candidate_cams_);
      problem_->point_in_world.swap(candidate_points_);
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

void BundleSolver::Optimize(int iterations, bool robust) {
  robust_ = robust;
  Cost cost = EvaluateCost(problem_->cam_from_world, problem_->point_in_world);
  // Reset per phase, as g2o's optimize() does on each of ORB-SLAM2's two calls.
  double lambda = kInitialLambda, nu = 2;
  for (int it = 0; it < iterations; ++it) {
    Linearize();
    if (linearized_count_ == 0) return;  // Nothing to adjust.
    const double before = cost.value;
    if (!TryStep(&lambda, &nu, &cost)) return;
    // Converged (Ceres' function tolerance): the steps left would only spend trials on
    // rounding noise, each a full reduction.
    if (before - cost.value <= kFunctionTolerance * before) return;
  }
}

void Validate(const BundleProblem& problem, double bf, const BundleOptions& options) {
  const int cameras = static_cast<int>(problem.cam_from_world.size());
  const int points = static_cast<int>(problem.point_in_world.size());
  Ensure(problem.fixed.size() == problem.cam_from_world.size(),
         "bundle adjustment: fixed has " + std::to_string(problem.fixed.size()) + " flags for " +
             std::to_string(cameras) + " cameras");
  Ensure(std::isfinite(bf) && bf > 0,
         "bundle adjustment: bf must be positive, got " + NumberText(bf));
  Ensure(options.iterations >= 0 && options.refine_iterations >= 0,
         "bundle adjustment: iterations and refine_iterations must be >= 0");
  for (size_t i = 0; i < problem.observations.size(); ++i) {
    const BundleObservation& obs = problem.observations[i];
    // The message is built only for a bad observation: 10^4 strings per call would show.
    if (obs.camera < 0 || obs.camera >= cameras)
      throw Error("bundle adjustment: observation " + std::to_string(i) + " has camera " +
                  std::to_string(obs.camera) + ", out of range [0, " + std::to_string(cameras) +
                  ")");
    if (obs.point < 0 || obs.point >= points)
      throw Error("bundle adjustment: observation " + std::to_string(i) + " has point " +
                  std::to_string(obs.point) + ", out of range [0, " + std::to_string(points) + ")");
    if (!(std::isfinite(obs.inv_sigma2) && obs.inv_sigma2 > 0))
      throw Error("bundle adjustment: observation " + std::to_string(i) + " has inv_sigma2 " +
                  NumberText(obs.inv_sigma2) + ", expected > 0");
  }
}

}  // namespace

std::vector<uint8_t> AdjustBundle(BundleProblem* problem, const Intrinsics& intrinsics, double bf,
                                  const BundleOptions& options) {
  Validate(*problem, bf, options);
  BundleSolver solver(problem, intrinsics, bf, options);
  solver.Optimize(options.iterations, /*robust=*/true);
  // As ORB-SLAM2: drop what is over the threshold (or behind its camera) after the robust
  // steps, refine without the kernel, then flag against the refined estimate.
  solver.Exclude(solver.Outliers());
  solver.Optimize(options.refine_iterations, /*robust=*/false);
  return solver.Outliers();
}

}  // namespace codedvo::odometry
