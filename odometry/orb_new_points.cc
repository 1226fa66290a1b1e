// New map points from matches between a new keyframe and its neighbours (ORB-SLAM2's
// LocalMapping::CreateNewMapPoints, RGB-D case), for the keypoints that CreateKeyFrame left
// without a point: those beyond ThDepth. A keypoint is matched in a neighbour
// (MatchForTriangulation), and the point is placed by whichever view measures it best:
// - triangulated (linear, DLT: Hartley and Zisserman, "Multiple View Geometry", 2nd ed.,
//   section 12.2) when the angle between the two rays exceeds the stereo angle of both depths,
//   2 atan(b / 2z) with b the virtual baseline;
// - else back-projected with the depth of the keyframe whose stereo angle is the larger (the
//   nearer one).
// It is kept if it lies in front of both cameras, reprojects within the 95 % chi2 band in both
// (5.991 sigma^2 on (u, v), 7.815 with u_R as well), and its distances agree with the two
// keypoints' scales within 1.5 x the scale factor. See orb_tracker.h.
#include <cmath>
#include <optional>

#include <Eigen/SVD>

#include "odometry/orb_tracker.h"

namespace codedvo::odometry {
namespace {

constexpr int kTriangulationNeighbours = 10;  // ORB-SLAM2's nn for stereo and RGB-D.
constexpr double kTriangulationWindowPx = 5.0;

// One view of a candidate point: its keyframe, keypoint and pose.
struct View {
  const KeyFrame* kf;
  int keypoint;
  const OrbKeypoint& Keypoint() const { return kf->features.orb.keypoints[keypoint]; }
  float Depth() const { return kf->features.depth_m[keypoint]; }
  double RightU() const { return kf->features.right_u[keypoint]; }
  bool HasDepth() const { return RightU() >= 0; }
};

Eigen::Vector3d RayInWorld(const View& v, const Intrinsics& k) {
  const OrbKeypoint& kp = v.Keypoint();
  return v.kf->cam_from_world.linear().transpose() * k.BackProject(kp.x, kp.y, 1.0);
}

std::optional<Eigen::Vector3d> TriangulateLinear(const View& a, const View& b,
                                                 const Intrinsics& k) {
  Eigen::Matrix4d system;
  int row = 0;
  for (const View* v : {&a, &b}) {
    const Eigen::Matrix<double, 3, 4> cam_from_world = v->kf->cam_from_world.matrix().topRows(3);
    const OrbKeypoint& kp = v->Keypoint();
    const double xn = (kp.x - k.cx) / k.fx, yn = (kp.y - k.cy) / k.fy;
    system.row(row++) = xn * cam_from_world.row(2) - cam_from_world.row(0);
    system.row(row++) = yn * cam_from_world.row(2) - cam_from_world.row(1);
  }
  const Eigen::Vector4d x =
      Eigen::JacobiSVD<Eigen::Matrix4d>(system, Eigen::ComputeFullV).matrixV().col(3);
  if (std::abs(x.w()) < 1e-12) return std::nullopt;
  return Eigen::Vector3d(x.head<3>() / x.w());
}

// The point seen by both views, placed as the file comment says, or nullopt.
std::optional<Eigen::Vector3d> PlacePoint(const View& a, const View& b, const Intrinsics& k,
                                          double baseline_m) {
  const Eigen::Vector3d ray_a = RayInWorld(a, k), ray_b = RayInWorld(b, k);
  const double cos_rays = ray_a.dot(ray_b) / (ray_a.norm() * ray_b.norm());
  // cos of the stereo angle; above any cos_rays where the view has no depth.
  const auto cos_stereo = [&](const View& v) {
    return v.HasDepth() ? std::cos(2.0 * std::atan2(baseline_m / 2.0, v.Depth())) : cos_rays + 1;
  };
  const double cos_a = cos_stereo(a), cos_b = cos_stereo(b);
  if (cos_rays < std::min(cos_a, cos_b) && cos_rays > 0 &&
      (a.HasDepth() || b.HasDepth() || cos_rays < 0.9998))
    return TriangulateLinear(a, b, k);
  const auto from_depth = [&](const View& v) -> Eigen::Vector3d {
    const OrbKeypoint& kp = v.Keypoint();
    return v.kf->cam_from_world.inverse() * k.BackProject(kp.x, kp.y, v.Depth());
  };
  if (a.HasDepth() && cos_a < cos_b) return from_depth(a);
  if (b.HasDepth() && cos_b < cos_a) return from_depth(b);
  return std::nullopt;
}

// Whether the point is in front of the view and reprojects within the 95 % chi2 band.
bool Reprojects(const View& v, const Eigen::Vector3d& point_in_world, const Intrinsics& k,
                double bf) {
  const Eigen::Vector3d in_cam = v.kf->cam_from_world * point_in_world;
  if (in_cam.z() <= 0) return false;
  const Eigen::Vector2d px = k.Project(in_cam);
  const OrbKeypoint& kp = v.Keypoint();
  const double s = v.kf->features.orb.level_scales[kp.level];
  double e2 = (px - Eigen::Vector2d(kp.x, kp.y)).squaredNorm();
  double chi2 = 5.991;
  if (v.HasDepth()) {
    const double er = px.x() - bf / in_cam.z() - v.RightU();
    e2 += er * er;
    chi2 = 7.815;
  }
  return e2 <= chi2 * s * s;
}

// Whether the distances from the two centres agree with the keypoints' levels.
bool ScaleConsistent(const View& a, const View& b, const Eigen::Vector3d& point_in_world) {
  const double dist_a = (point_in_world - a.kf->Centre()).norm();
  const double dist_b = (point_in_world - b.kf->Centre()).norm();
  if (dist_a == 0 || dist_b == 0) return false;
  const auto& scales = a.kf->features.orb.level_scales;
  const double ratio_dist = dist_b / dist_a;
  const double ratio_octave = scales[a.Keypoint().level] / scales[b.Keypoint().level];
  const double factor = 1.5 * (scales.size() > 1 ? scales[1] : 1.2);
  return ratio_dist * factor >= ratio_octave && ratio_dist <= ratio_octave * factor;
}

}  // namespace

int OrbTracker::CreateNewMapPoints(int kf) {
  const double baseline_m = bf_ / k_.fx;
  int made = 0;
  for (int n : map_.BestCovisibles(kf, kTriangulationNeighbours)) {
    // Too close to add information to the depth (ORB-SLAM2: nearer than the stereo baseline).
    if ((map_.keyframes[n].Centre() - map_.keyframes[kf].Centre()).norm() < baseline_m) continue;
    for (const auto& [i, j] :
         MatchForTriangulation(map_.keyframes[kf], map_.keyframes[n], k_, kTriangulationWindowPx)) {
      const View a{&map_.keyframes[kf], i}, b{&map_.keyframes[n], j};
      const std::optional<Eigen::Vector3d> point = PlacePoint(a, b, k_, baseline_m);
      if (!point || !Reprojects(a, *point, k_, bf_) || !Reprojects(b, *point, k_, bf_) ||
          !ScaleConsistent(a, b, *point))
        continue;
      MapPoint created;
      created.position = *point;
      created.first_keyframe = kf;
      const int p = static_cast<int>(map_.points.size());
      map_.points.push_back(std::move(created));
      map_.AddObservation(p, kf, i);
      map_.AddObservation(p, n, j);
      map_.UpdatePoint(p);
      recent_points_.push_back(p);
      ++made;
      ++triangulated_points_;
    }
  }
  return made;
}

}  // namespace codedvo::odometry
