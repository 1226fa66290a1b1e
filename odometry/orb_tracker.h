// The ORB backend: RGB-D tracking and local mapping in the manner of ORB-SLAM2 (Mur-Artal and
// Tardos, "ORB-SLAM2: an Open-Source SLAM System for Monocular, Stereo and RGB-D Cameras", IEEE
// T-RO 2017), without loop closing or relocalisation, run in one thread so that it is
// deterministic. Per frame:
// 1. predict the pose by constant velocity, T_k = V T_{k-1}, V = T_{k-1} T_{k-2}^-1 (cam from
//    world), and match the last frame's points (map points and points made from its depth)
//    by projection; with too few matches, match the reference keyframe by descriptor;
// 2. optimise the pose (pose_optimizer.h), then match the local map (keyframes that see the
//    frame's points and their best covisible neighbours) and optimise again;
// 3. insert a keyframe by ORB-SLAM2's rules (tracking weak against the reference keyframe, or
//    too few close points tracked), with map points from the depth of its close keypoints;
// 4. local mapping on each keyframe: cull recent points seen too rarely, make points for its
//    far keypoints matched in its neighbours (orb_new_points.cc), fuse duplicates with the
//    neighbours; then local bundle adjustment (bundle_adjuster.h) of a copy of that state, on
//    a worker thread if there is one, applied when the next keyframe is made or two frames
//    later, whichever comes first (the frames in between track against the map as it was;
//    ORB-SLAM2's runs on its own thread too, but its results land whenever it finishes); then
//    erase the outlier observations and cull the keyframe's neighbours whose close points are
//    nearly all seen by three other keyframes.
// When tracking fails the frame keeps the predicted pose and the map restarts from its depth.
// Frame poses are stored relative to their reference keyframe, so later refinement of the
// keyframes moves them too (as ORB-SLAM2's trajectory output). Internal to the odometry.
#pragma once

#include <functional>
#include <future>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "core/image.h"
#include "odometry/bundle_adjuster.h"
#include "odometry/intrinsics.h"
#include "odometry/orb_backend_options.h"
#include "odometry/orb_map.h"
#include "odometry/orb_matcher.h"

namespace codedvo::odometry {

class OrbTracker {
 public:
  // depth_outlier_deviation > 0: keypoint depths are repaired as depth_filter.h says.
  // concurrent_mapping: local bundle adjustment runs on a worker thread while the next frames
  // are tracked; the trajectory is the same either way (see FinishLocalBundle).
  OrbTracker(const Intrinsics& intrinsics, const OrbBackendOptions& options,
             double depth_outlier_deviation, const Eigen::Isometry3d& world_from_first,
             bool concurrent_mapping = false);

  // Tracks the next frame (features from ExtractOrb, depth 0 where invalid). Returns true when
  // it was tracked, false when it was lost (its pose is then the prediction, and the map
  // restarts from it).
  bool Track(OrbFeatures features, const Image& depth_m);

  // Applies the last local bundle adjustment; call after the last frame, before WorldFromCams.
  void Flush() { FinishLocalBundle(); }
  // The pose of every frame so far, camera-to-world, with the keyframes' refinements applied.
  std::vector<Eigen::Isometry3d> WorldFromCams() const;
  // Keyframes made, and those of them culled as redundant.
  int KeyFrames() const { return static_cast<int>(map_.keyframes.size()); }
  int CulledKeyFrames() const { return culled_keyframes_; }
  // Map points made from matches between keyframes (orb_new_points.cc), culled ones included.
  int TriangulatedPoints() const { return triangulated_points_; }
  // Time spent in local mapping (what ORB-SLAM2 runs on its own thread), seconds.
  double MappingSeconds() const { return mapping_seconds_; }
  int Restarts() const { return restarts_; }

 private:
  // A local bundle adjustment started at a keyframe and not yet applied: the problem (a copy
  // of the map's state), what its cameras, points and observations are in the map, and the
  // outlier flags to come.
  struct PendingBundle {
    int kf = 0;
    int started_frame = 0;
    BundleProblem problem;
    std::map<int, int> camera_of;               // Keyframe -> camera index in the problem.
    std::vector<int> points;                    // Problem point j -> map point.
    std::vector<std::pair<int, int>> observed;  // Per observation: (point, keyframe).
    std::future<std::vector<uint8_t>> outliers;
  };
  // Frames after its start at which a pending adjustment is applied at the latest.
  static constexpr int kMaxBundleLagFrames = 2;

  struct FramePose {
    int reference = -1;  // Keyframe, or -1: cam_from_ref is cam_from_world.
    Eigen::Isometry3d cam_from_ref = Eigen::Isometry3d::Identity();
  };

  // Tracking (orb_tracker.cc).
  bool Initialise(TrackFrame* frame);
  void Restart();
  void UpdateLastFrame();
  bool TrackWithMotionModel(TrackFrame* frame);
  bool TrackReferenceKeyFrame(TrackFrame* frame);
  bool TrackLocalMap(TrackFrame* frame);
  void UpdateLocalMap(const TrackFrame& frame);
  int OptimizeFramePose(TrackFrame* frame) const;
  int DiscardOutliers(TrackFrame* frame) const;
  bool NeedNewKeyFrame(const TrackFrame& frame) const;
  void RecordPose(const TrackFrame& frame);
  // Runs work, its time counted as local mapping.
  void TimeMapping(const std::function<void()>& work);
  void CleanForNextFrame(TrackFrame* frame) const;

  // Local mapping (orb_local_mapping.cc).
  int CreateKeyFrame(TrackFrame* frame);
  int AddPointFromDepth(int kf, int keypoint);
  void ProcessNewKeyFrame(int kf);
  void CullRecentPoints(int kf);
  // orb_new_points.cc: points for kf's keypoints matched in its neighbours; returns the count.
  int CreateNewMapPoints(int kf);
  void FuseWithNeighbours(int kf);
  void StartLocalBundle(int kf);
  void BuildLocalBundle(int kf, PendingBundle* pending) const;
  void FinishLocalBundle();
  void CullKeyFrames(int kf);

  Intrinsics k_;
  OrbBackendOptions options_;
  double bf_;
  double depth_outlier_deviation_;
  OrbMap map_;
  TrackFrame last_;
  bool initialised_ = false;
  bool has_last_ = false;
  Eigen::Isometry3d first_cam_from_world_;
  Eigen::Isometry3d velocity_ = Eigen::Isometry3d::Identity();  // cam_k from cam_{k-1}.
  int frames_ = 0;
  int restarts_ = 0;
  int culled_keyframes_ = 0;
  int triangulated_points_ = 0;
  double mapping_seconds_ = 0.0;
  int reference_kf_ = -1;
  int first_kf_ = 0;  // First keyframe since the last restart (held in bundle adjustment).
  int last_kf_frame_ = -1;
  int matches_inliers_ = 0;
  // The local map's points of the last frame that shared points with the map (kept when a frame
  // shares none, as ORB-SLAM2), and the points made since the last three keyframes.
  std::vector<int> local_points_, recent_points_;
  std::vector<FramePose> poses_;
  bool concurrent_mapping_ = false;
  std::unique_ptr<PendingBundle> pending_bundle_;  // Last member: its worker ends first.
};

}  // namespace codedvo::odometry
