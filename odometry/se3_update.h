// Shared pieces of the odometry's two solvers (pose_optimizer.h, bundle_adjuster.h): the RGB-D
// "stereo" reprojection residual r = (u - u_k, v - v_k, [u - bf/z - u_R]) and its Jacobian, the
// left se(3) update of g2o's VertexSE3Expmap, T <- Exp(xi) T with xi = (omega, upsilon)
// (Barfoot, "State Estimation for Robotics", 2017, eqs. 7.83-7.86: the rotation by Rodrigues'
// formula, the translation through the left Jacobian V of SO(3)), and g2o's Huber kernel on
// chi2 (delta^2 = the chi2 threshold, as ORB-SLAM2's Optimizer sets it). Internal to the
// odometry.
#pragma once

#include <cmath>

#include <Eigen/Geometry>

#include "odometry/intrinsics.h"

namespace codedvo::odometry {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// r = prediction - keypoint (pixel, right_u) at camera-frame point p (p.z() > 0); the third
// row is 0 for a keypoint without depth (right_u < 0).
inline Eigen::Vector3d StereoResidual(const Eigen::Vector2d& pixel, double right_u,
                                      const Eigen::Vector3d& p, const Intrinsics& in, double bf) {
  const double inv_z = 1.0 / p.z();
  const double u = in.fx * p.x() * inv_z + in.cx, v = in.fy * p.y() * inv_z + in.cy;
  return {u - pixel.x(), v - pixel.y(), right_u < 0 ? 0.0 : u - bf * inv_z - right_u};
}

// d StereoResidual / d p.
inline Eigen::Matrix3d StereoResidualJacobian(double right_u, const Eigen::Vector3d& p,
                                              const Intrinsics& in, double bf) {
  const double inv_z = 1.0 / p.z(), inv_z2 = inv_z * inv_z;
  Eigen::Matrix3d j;
  j.row(0) << in.fx * inv_z, 0, -in.fx * p.x() * inv_z2;
  j.row(1) << 0, in.fy * inv_z, -in.fy * p.y() * inv_z2;
  j.row(2) = j.row(0);
  j(2, 2) += bf * inv_z2;  // d(-bf/z)/dz.
  if (right_u < 0) j.row(2).setZero();
  return j;
}

// A solver's cost at an estimate.
struct Cost {
  double value = 0;
  int behind = 0;  // Active observations with depth <= 0: not in value, so a step may not add any.
};

inline Eigen::Matrix3d Skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

// pose with its rotation made orthonormal again (through a normalised quaternion, as g2o's
// SE3Quat). Isometry3d's inverse() transposes the rotation, so a pose a rounding away from
// SO(3) that is composed with its own inverse frame after frame (a tracker lost on every frame,
// restarting where it was) grows that error about threefold per frame.
inline Eigen::Isometry3d Orthonormalised(const Eigen::Isometry3d& pose) {
  Eigen::Isometry3d out = pose;
  out.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
  return out;
}

// T <- Exp(xi) T. The rotation goes through a normalised quaternion so that many composed
// updates stay orthonormal to rounding (as g2o's SE3Quat).
inline Eigen::Isometry3d LeftUpdate(const Vector6d& xi, const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d omega = xi.head<3>();
  const double theta2 = omega.squaredNorm(), theta = std::sqrt(theta2);
  // Series below 1e-4 rad: the closed forms lose all digits there, the series none.
  const bool small = theta < 1e-4;
  const double half_sinc = small ? 0.5 - theta2 / 48 : std::sin(theta / 2) / theta;
  const double b = small ? 0.5 - theta2 / 24 : (1 - std::cos(theta)) / theta2;
  const double c = small ? 1.0 / 6 - theta2 / 120 : (theta - std::sin(theta)) / (theta2 * theta);
  const Eigen::Quaterniond dq(std::cos(theta / 2), half_sinc * omega.x(), half_sinc * omega.y(),
                              half_sinc * omega.z());
  const Eigen::Matrix3d w = Skew(omega);
  const Eigen::Matrix3d v = Eigen::Matrix3d::Identity() + b * w + c * w * w;
  const Eigen::Quaterniond q = (dq * Eigen::Quaterniond(pose.linear())).normalized();
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = q.toRotationMatrix();
  out.translation() = dq.toRotationMatrix() * pose.translation() + v * xi.tail<3>();
  return out;
}

inline double HuberCost(double chi2, double delta) {
  return chi2 <= delta * delta ? chi2 : 2 * delta * std::sqrt(chi2) - delta * delta;
}

// rho'(chi2): g2o scales the information by it (first-order IRLS, no rho'' term).
inline double HuberWeight(double chi2, double delta) {
  return chi2 <= delta * delta ? 1.0 : delta / std::sqrt(chi2);
}

}  // namespace codedvo::odometry
