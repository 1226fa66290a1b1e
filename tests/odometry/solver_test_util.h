// Shared by the solver tests (pose_optimizer_test.cc, bundle_adjuster_test.cc): a 640x480
// camera with the virtual baseline of ORB-SLAM2's RGB-D setting, and poses from rotation vectors.
#pragma once

#include <random>

#include <Eigen/Geometry>

#include "odometry/intrinsics.h"

namespace codedvo::odometry::testing {

constexpr double kFocal = 480;
constexpr double kBf = 0.08 * kFocal;
constexpr double kScale = 1.2;  // ORB pyramid scale: sigma of level l is kScale^l pixels.
constexpr double kPi = 3.14159265358979323846;

inline Intrinsics TestIntrinsics() {
  Intrinsics in;
  in.width = 640;
  in.height = 480;
  in.fx = in.fy = kFocal;
  in.cx = 319.5;
  in.cy = 239.5;
  return in;
}

inline Eigen::Isometry3d MakePose(const Eigen::Vector3d& rotation_vector,
                                  const Eigen::Vector3d& translation) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (rotation_vector.norm() > 0)
    pose.linear() =
        Eigen::AngleAxisd(rotation_vector.norm(), rotation_vector.normalized()).toRotationMatrix();
  pose.translation() = translation;
  return pose;
}

// A unit vector in a direction drawn from rng (isotropic).
inline Eigen::Vector3d RandomDirection(std::mt19937& rng) {
  std::normal_distribution<double> gauss(0, 1);
  return Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized();
}

// pose moved by `metres` and turned by `degrees` (applied on the left), in directions drawn
// from rng.
inline Eigen::Isometry3d Perturbed(const Eigen::Isometry3d& pose, double metres, double degrees,
                                   std::mt19937& rng) {
  const Eigen::Vector3d axis = RandomDirection(rng), shift = RandomDirection(rng);
  return MakePose(degrees * kPi / 180 * axis, metres * shift) * pose;
}

}  // namespace codedvo::odometry::testing
