// Local bundle adjustment of ORB-SLAM2's local mapping (Mur-Artal and Tardos, T-RO 2017,
// section VI-D, eq. 3): over the local keyframes' poses T_k and the points X_j they see,
//   min sum_{k,j} rho( || x_kj - pi(T_k X_j) ||^2_{Sigma_kj} ),
// with the residual, Sigma and rho of pose_optimizer.h. Keyframes that see the points but are
// not local are held fixed. Levenberg-Marquardt on the reduced camera system (Schur complement
// over the points, Triggs et al., "Bundle Adjustment - A Modern Synthesis", 2000, section 6.1),
// pose updates on se(3). As ORB-SLAM2: `iterations` steps with the Huber kernel, then the
// observations over chi2 95 % (or behind their camera) are dropped and `refine_iterations` more
// steps run without the kernel.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "odometry/intrinsics.h"

namespace codedvo::odometry {

struct BundleObservation {
  int camera = 0;  // Index into BundleProblem::cam_from_world.
  int point = 0;   // Index into BundleProblem::point_in_world.
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double right_u = -1.0;    // As PoseObservation: < 0 for a 2D residual.
  double inv_sigma2 = 1.0;  // 1 / s^(2 level).
};

struct BundleProblem {
  std::vector<Eigen::Isometry3d> cam_from_world;
  std::vector<uint8_t> fixed;  // fixed[k] != 0: camera k is held.
  std::vector<Eigen::Vector3d> point_in_world;
  std::vector<BundleObservation> observations;
};

struct BundleOptions {
  int iterations = 5;          // Steps with the Huber kernel.
  int refine_iterations = 10;  // Steps after the outliers are dropped.
  double chi2_mono = 5.991;    // Outlier threshold, 2D residuals.
  double chi2_stereo = 7.815;  // Outlier threshold, 3D residuals.
};

// Adjusts the free cameras and all points of *problem in place. Returns one flag per
// observation: 1 where it is an outlier after the adjustment (the caller erases those
// observations from its map). Deterministic: the same problem gives the same bytes. Throws
// codedvo::Error for an index out of range or fixed.size() != cam_from_world.size().
std::vector<uint8_t> AdjustBundle(BundleProblem* problem, const Intrinsics& intrinsics, double bf,
                                  const BundleOptions& options);

}  // namespace codedvo::odometry
