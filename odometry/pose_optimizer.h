// Motion-only pose optimisation of ORB-SLAM2's tracking (Mur-Artal and Tardos, T-RO 2017,
// section III and eq. 2): with X_i the map points and x_i their keypoints,
//   T* = argmin_T sum_i rho( || x_i - pi(T X_i) ||^2_{Sigma_i} ),
// rho the Huber kernel. RGB-D keypoints with depth z carry a third coordinate, a virtual right
// image's u_R = u - bf / z (bf: the virtual baseline times fx), so
//   pi(X) = (fx x/z + cx, fy y/z + cy, fx x/z + cx - bf/z)  ("stereo" residual, chi2(3 dof)),
// and keypoints without depth use the first two (chi2(2 dof)). Sigma_i = s^(2 l_i) I, the
// scale of keypoint i's pyramid level. As ORB-SLAM2: 4 rounds of 10 Gauss-Newton/LM steps on
// se(3); after each round, observations over chi2 95 % (5.991 mono, 7.815 stereo) are marked
// outliers and left out of the next round (but re-tested after it); the last round has no
// robust kernel.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "odometry/intrinsics.h"

namespace codedvo::odometry {

// One 2D-3D correspondence.
struct PoseObservation {
  Eigen::Vector3d point_in_world = Eigen::Vector3d::Zero();
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // Keypoint, level-0 pixels.
  double right_u = -1.0;    // u - bf / depth of the keypoint; < 0: no depth (2D residual).
  double inv_sigma2 = 1.0;  // 1 / s^(2 level).
};

struct PoseOptimizerOptions {
  int rounds = 4;              // Outlier-classification rounds.
  int iterations = 10;         // Solver steps per round.
  double chi2_mono = 5.991;    // Outlier threshold, 2D residuals.
  double chi2_stereo = 7.815;  // Outlier threshold, 3D residuals.
};

// Refines *cam_from_world from its current value (the prediction) over the observations, and
// sets (*outlier)[i] (resized to observations.size()) for those over the threshold after the
// last round. Points behind the camera count as outliers. Returns the number of inliers; with
// fewer than 3 observations it changes nothing and returns 0. bf > 0 is the virtual stereo
// baseline times fx, pixels x metres.
int OptimizePose(const std::vector<PoseObservation>& observations, const Intrinsics& intrinsics,
                 double bf, const PoseOptimizerOptions& options, Eigen::Isometry3d* cam_from_world,
                 std::vector<uint8_t>* outlier);

}  // namespace codedvo::odometry
