// Pinhole intrinsics of the odometry's frames and the projection they define:
//   u = fx x / z + cx,  v = fy y / z + cy  (x right, y down, z forward, metres -> pixels),
// with (0, 0) the centre of the top-left pixel. The frames are undistorted (our renders and the
// TUM / ICL-NUIM readers give pinhole images), so there is no distortion model.
#pragma once

#include <Eigen/Core>

namespace codedvo::odometry {

struct Intrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // Throws naming the field unless the size is positive and fx, fy > 0, cx, cy finite.
  void Check() const;

  // Pixel of a point in the camera frame (z > 0 is the caller's to check).
  Eigen::Vector2d Project(const Eigen::Vector3d& point_in_cam) const {
    return {fx * point_in_cam.x() / point_in_cam.z() + cx,
            fy * point_in_cam.y() / point_in_cam.z() + cy};
  }
  // The point in the camera frame at pixel (u, v) with planar depth z_m.
  Eigen::Vector3d BackProject(double u, double v, double z_m) const {
    return {(u - cx) * z_m / fx, (v - cy) * z_m / fy, z_m};
  }
  bool Contains(const Eigen::Vector2d& px) const {
    return px.x() >= 0 && px.y() >= 0 && px.x() <= width - 1 && px.y() <= height - 1;
  }
};

}  // namespace codedvo::odometry
