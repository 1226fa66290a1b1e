// Descriptor matching of the ORB backend, as ORB-SLAM2's ORBmatcher (Mur-Artal and Tardos,
// T-RO 2015, sections V-B and V-D): a map point is projected with a predicted pose, and the
// keypoints in a window around its projection (the window scaled by the level's scale) are
// compared by Hamming distance. A match needs a distance <= kMatchHigh; matches from the last
// frame must also agree on the keypoints' rotation (the three strongest bins of a 30-bin
// histogram of angle differences), local-map matches must pass a ratio test against the second
// best. Internal to the orb backend.
#pragma once

#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "odometry/intrinsics.h"
#include "odometry/orb_map.h"

namespace codedvo::odometry {

inline constexpr int kMatchHigh = 100;  // ORB-SLAM2's TH_HIGH.
inline constexpr int kMatchLow = 50;    // ORB-SLAM2's TH_LOW.

// A frame being tracked: its features, pose and matches.
struct TrackFrame {
  int index = 0;
  FrameFeatures features;
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  std::vector<int> points;                      // Per keypoint: map point, kNoPoint or kTempPoint.
  std::vector<Eigen::Vector3d> temp_points;     // Per keypoint: position of a kTempPoint, world.
  std::vector<OrbDescriptor> temp_descriptors;  // Per keypoint: descriptor of a kTempPoint.
  std::vector<uint8_t> outliers;                // Per keypoint: rejected by the pose optimiser.

  explicit TrackFrame(int frame_index = 0, FrameFeatures f = {});
  Eigen::Vector3d Centre() const { return cam_from_world.inverse().translation(); }
  // The matched point's position (map or temporary) of keypoint i.
  Eigen::Vector3d PointOf(int i, const OrbMap& map) const;
};

// Matches last's points (map and temporary, outliers skipped) into current at its pose:
// ORB-SLAM2's motion-model search, window window_px x the last keypoint's scale, levels chosen
// by the motion along the optical axis (forward: same or coarser than the last keypoint's;
// backward: same or finer; else +-1), a depth-consistency check on right_u. Returns the number
// of matches written into current->points / temp_points.
int MatchLastFrame(const TrackFrame& last, const OrbMap& map, const Intrinsics& k, double bf,
                   double window_px, TrackFrame* current);

// A local map point predicted in view of the current frame.
struct ProjectedPoint {
  int point = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  double right_u = -1.0;  // Its projection in the virtual right image.
  int level = 0;          // Predicted level.
  double view_cos = 1.0;  // Cosine between the viewing ray and the point's mean normal.
};

// Whether map point p is in the frustum of a camera at cam_from_world (in the image, within
// its distance range, viewed within 60 degrees of its normal); fills *projected if so.
bool ProjectInFrustum(const OrbMap& map, int p, const Eigen::Isometry3d& cam_from_world,
                      const Intrinsics& k, double bf, ProjectedPoint* projected);

// Matches the projected local map points into current's free keypoints (ORB-SLAM2's
// SearchLocalPoints: window window_px x (2.5 if viewed head-on, else 4) x scale, levels
// [predicted - 1, predicted], ratio 0.8). Returns the number of new matches.
int MatchLocalPoints(const std::vector<ProjectedPoint>& projected, const OrbMap& map,
                     double window_px, TrackFrame* current);

// Matches current's keypoints to keyframe kf's map points by descriptor alone (the fallback
// when the motion model fails; ORB-SLAM2 uses a bag-of-words index here, we compare all
// pairs): distance <= kMatchLow, best/second ratio 0.7, rotation-consistent. Returns the count.
int MatchKeyFrameByDescriptor(const KeyFrame& kf, const OrbMap& map, TrackFrame* current);

// Projects points (map points) into keyframe kf and, where a keypoint matches (distance <=
// kMatchLow, reprojection chi2 within 95 %), merges: a keypoint without a point gets an
// observation, one with another point keeps the point with more observations (ORB-SLAM2's
// Fuse). Returns the number of merges.
int FuseIntoKeyFrame(int kf, const std::vector<int>& points, const Intrinsics& k, double bf,
                     OrbMap* map);

// Pairs (keypoint of kf1, keypoint of kf2), both without a map point, that see one scene point
// (ORB-SLAM2's SearchForTriangulation, guided by kf1's depth where ORB-SLAM2 uses its bag of
// words): kf1's keypoint, back-projected with its depth and projected into kf2, has kf2's
// keypoint within window_px x its scale, at a level within one of it, with distance <=
// kMatchLow, within the 95 % chi2 band of the epipolar line (3.84 sigma^2), the closest such,
// each kf2 keypoint used once, rotation-consistent. Keypoints without depth are not matched.
std::vector<std::pair<int, int>> MatchForTriangulation(const KeyFrame& kf1, const KeyFrame& kf2,
                                                       const Intrinsics& k, double window_px);

}  // namespace codedvo::odometry
