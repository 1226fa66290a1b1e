// Tracking of the ORB backend (ORB-SLAM2's Tracking, RGB-D path); see orb_tracker.h.
#include "odometry/orb_tracker.h"

#include <algorithm>
#include <chrono>
#include <utility>

#include "odometry/pose_optimizer.h"
#include "odometry/se3_update.h"

namespace codedvo::odometry {
namespace {

constexpr int kMinInitialPoints = 50;  // Keypoints with depth needed to start a map.
constexpr int kMinTempPoints = 100;    // Last-frame depth points made beyond ThDepth at least.

bool HasPoint(const TrackFrame& frame, int i) {
  return frame.points[i] != kNoPoint;
}

}  // namespace

OrbTracker::OrbTracker(const Intrinsics& intrinsics, const OrbBackendOptions& options,
                       double depth_outlier_deviation, const Eigen::Isometry3d& world_from_first,
                       bool concurrent_mapping)
    : k_(intrinsics),
      options_(options),
      bf_(options.virtual_baseline_m * intrinsics.fx),
      depth_outlier_deviation_(depth_outlier_deviation),
      first_cam_from_world_(Orthonormalised(world_from_first).inverse()),
      concurrent_mapping_(concurrent_mapping) {
  options_.Check();
  k_.Check();
}

bool OrbTracker::Track(OrbFeatures features, const Image& depth_m) {
  if (map_.level_scales.empty()) map_.level_scales = features.level_scales;
  TrackFrame frame(frames_++, MakeFrameFeatures(std::move(features), depth_m, k_, bf_,
                                                depth_outlier_deviation_));
  if (pending_bundle_ && frame.index >= pending_bundle_->started_frame + kMaxBundleLagFrames)
    TimeMapping([this] { FinishLocalBundle(); });
  if (has_last_) UpdateLastFrame();
  const Eigen::Isometry3d predicted =
      has_last_ ? Orthonormalised(velocity_ * last_.cam_from_world) : first_cam_from_world_;
  bool ok = false;
  if (initialised_) {
    ok = (TrackWithMotionModel(&frame) || TrackReferenceKeyFrame(&frame)) && TrackLocalMap(&frame);
    ok = ok && frame.cam_from_world.matrix().allFinite();  // A diverged solve is a loss.
  }
  if (ok) {
    velocity_ = frame.cam_from_world * last_.cam_from_world.inverse();
    if (NeedNewKeyFrame(frame)) CreateKeyFrame(&frame);
  } else {
    frame.cam_from_world = predicted;
    std::fill(frame.points.begin(), frame.points.end(), kNoPoint);
    if (initialised_) {
      TimeMapping([this] { FinishLocalBundle(); });
      Restart();
    }
    // The first frame counts as tracked: it defines the map.
    ok = Initialise(&frame) && frame.index == 0;
  }
  RecordPose(frame);
  CleanForNextFrame(&frame);
  last_ = std::move(frame);
  has_last_ = true;
  return ok;
}

bool OrbTracker::Initialise(TrackFrame* frame) {
  int with_depth = 0;
  for (float z : frame->features.depth_m)
    with_depth += z > 0.0f;
  if (with_depth < kMinInitialPoints) return false;
  const int id = map_.AddKeyFrame(frame->index, frame->cam_from_world, frame->features);
  for (int i = 0; i < frame->features.Size(); ++i)
    if (frame->features.depth_m[i] > 0.0f) frame->points[i] = AddPointFromDepth(id, i);
  first_kf_ = reference_kf_ = id;
  last_kf_frame_ = frame->index;
  recent_points_.clear();
  initialised_ = true;
  return true;
}

void OrbTracker::Restart() {
  ++restarts_;
  for (MapPoint& point : map_.points)
    point.bad = true;  // Old keyframes keep their poses for the trajectory, not their points.
  for (KeyFrame& kf : map_.keyframes)
    std::fill(kf.points.begin(), kf.points.end(), kNoPoint);
  initialised_ = false;
}

// The last frame's pose from its reference keyframe (refined since), and temporary points
// from its depth where it has no map point: the closest first, all within ThDepth and at
// least kMinTempPoints (ORB-SLAM2's UpdateLastFrame).
void OrbTracker::UpdateLastFrame() {
  const FramePose& pose = poses_.back();
  if (pose.reference >= 0)
    last_.cam_from_world = pose.cam_from_ref * map_.KeyFrameCamFromWorld(pose.reference);
  if (!initialised_ || last_kf_frame_ == last_.index) return;
  const Eigen::Isometry3d world_from_cam = last_.cam_from_world.inverse();
  int made = 0;
  for (const auto& [z, i] : KeypointsByDepth(last_.features)) {
    if (!map_.Usable(last_.points[i]) || map_.points[last_.points[i]].observations.empty()) {
      const OrbKeypoint& kp = last_.features.orb.keypoints[i];
      last_.points[i] = kTempPoint;
      last_.temp_points[i] = world_from_cam * k_.BackProject(kp.x, kp.y, z);
      last_.temp_descriptors[i] = last_.features.orb.descriptors[i];
    }
    ++made;
    if (z > options_.th_depth_m && made > kMinTempPoints) break;
  }
}

bool OrbTracker::TrackWithMotionModel(TrackFrame* frame) {
  frame->cam_from_world = velocity_ * last_.cam_from_world;
  std::fill(frame->points.begin(), frame->points.end(), kNoPoint);
  const double window = options_.motion_window_px;
  int matches = MatchLastFrame(last_, map_, k_, bf_, window, frame);
  if (matches < options_.min_motion_matches) {
    std::fill(frame->points.begin(), frame->points.end(), kNoPoint);
    matches = MatchLastFrame(last_, map_, k_, bf_, 2 * window, frame);
  }
  if (matches < options_.min_motion_matches) return false;
  OptimizeFramePose(frame);
  return DiscardOutliers(frame) >= 10;
}

bool OrbTracker::TrackReferenceKeyFrame(TrackFrame* frame) {
  std::fill(frame->points.begin(), frame->points.end(), kNoPoint);
  if (MatchKeyFrameByDescriptor(map_.keyframes[reference_kf_], map_, frame) < 15) return false;
  frame->cam_from_world = last_.cam_from_world;
  OptimizeFramePose(frame);
  return DiscardOutliers(frame) >= 10;
}

int OrbTracker::OptimizeFramePose(TrackFrame* frame) const {
  std::vector<PoseObservation> observations;
  std::vector<int> keypoints;
  const auto& scales = frame->features.orb.level_scales;
  for (int i = 0; i < frame->features.Size(); ++i) {
    if (!HasPoint(*frame, i)) continue;
    const OrbKeypoint& kp = frame->features.orb.keypoints[i];
    const double s = scales[kp.level];
    observations.push_back({frame->PointOf(i, map_), Eigen::Vector2d(kp.x, kp.y),
                            frame->features.right_u[i], 1.0 / (s * s)});
    keypoints.push_back(i);
  }
  std::vector<uint8_t> outlier;
  const int inliers =
      OptimizePose(observations, k_, bf_, PoseOptimizerOptions{}, &frame->cam_from_world, &outlier);
  std::fill(frame->outliers.begin(), frame->outliers.end(), 0);
  for (size_t o = 0; o < keypoints.size(); ++o)
    frame->outliers[keypoints[o]] = outlier.empty() ? 1 : outlier[o];
  return inliers;
}

// Drops the outliers' matches; returns the matches left to map points with observations.
int OrbTracker::DiscardOutliers(TrackFrame* frame) const {
  int to_map = 0;
  for (int i = 0; i < frame->features.Size(); ++i) {
    if (!HasPoint(*frame, i)) continue;
    if (frame->outliers[i]) {
      frame->points[i] = kNoPoint;
      frame->outliers[i] = 0;
    } else if (map_.Usable(frame->points[i]) &&
               !map_.points[frame->points[i]].observations.empty()) {
      ++to_map;
    }
  }
  return to_map;
}

bool OrbTracker::TrackLocalMap(TrackFrame* frame) {
  UpdateLocalMap(*frame);
  for (int i = 0; i < frame->features.Size(); ++i) {
    const int p = frame->points[i];
    if (p == kNoPoint || p == kTempPoint) continue;
    if (map_.points[p].bad) {
      frame->points[i] = kNoPoint;
      continue;
    }
    ++map_.points[p].visible;
    map_.points[p].last_seen_frame = frame->index;
  }
  std::vector<ProjectedPoint> projected;
  for (int p : local_points_) {
    MapPoint& point = map_.points[p];
    if (point.bad || point.last_seen_frame == frame->index) continue;
    ProjectedPoint pp;
    if (!ProjectInFrustum(map_, p, frame->cam_from_world, k_, bf_, &pp)) continue;
    ++point.visible;
    projected.push_back(pp);
  }
  MatchLocalPoints(projected, map_, options_.local_window_px, frame);
  OptimizeFramePose(frame);
  matches_inliers_ = 0;
  for (int i = 0; i < frame->features.Size(); ++i) {
    const int p = frame->points[i];
    if (p < 0 || frame->outliers[i]) continue;
    ++map_.points[p].found;
    matches_inliers_ += !map_.points[p].observations.empty();
  }
  return matches_inliers_ >= options_.min_local_map_inliers;
}

// The keyframes that see the frame's points, each with its best covisible neighbour (at most
// 80 in all), and their points; the reference keyframe is the one sharing the most points.
void OrbTracker::UpdateLocalMap(const TrackFrame& frame) {
  std::map<int, int> shared;
  for (int i = 0; i < frame.features.Size(); ++i)
    if (map_.Usable(frame.points[i]))
      for (const auto& [kf, keypoint] : map_.points[frame.points[i]].observations)
        ++shared[kf];
  if (shared.empty()) return;
  std::vector<int> local_keyframes;
  int best = 0;
  for (const auto& [kf, count] : shared) {
    local_keyframes.push_back(kf);
    map_.keyframes[kf].local_frame = frame.index;
    if (count > best) best = count, reference_kf_ = kf;
  }
  const size_t direct = local_keyframes.size();
  for (size_t j = 0; j < direct && local_keyframes.size() < 80; ++j)
    for (int neighbour : map_.BestCovisibles(local_keyframes[j], 10)) {
      if (map_.keyframes[neighbour].local_frame == frame.index) continue;
      map_.keyframes[neighbour].local_frame = frame.index;
      local_keyframes.push_back(neighbour);
      break;
    }
  local_points_.clear();
  for (int kf : local_keyframes)
    for (int p : map_.keyframes[kf].points)
      if (map_.Usable(p) && map_.points[p].local_map_frame != frame.index) {
        map_.points[p].local_map_frame = frame.index;
        local_points_.push_back(p);
      }
}

// ORB-SLAM2's NeedNewKeyFrame for RGB-D, local mapping busy while a bundle adjustment is
// pending: insert when tracking is weak against the reference keyframe or too few close
// points are tracked, and enough points are tracked to make a good keyframe; while mapping is
// busy, only when a keyframe is overdue or tracking is very weak (ORB-SLAM2 then interrupts
// its adjustment; here it is finished first).
bool OrbTracker::NeedNewKeyFrame(const TrackFrame& frame) const {
  const int keyframes = static_cast<int>(map_.keyframes.size()) - first_kf_;
  const int min_weight = keyframes <= 2 ? 2 : 3;
  int reference_matches = 0;
  for (int p : map_.keyframes[reference_kf_].points)
    reference_matches += map_.Usable(p) && map_.points[p].observation_weight >= min_weight;
  int tracked_close = 0, untracked_close = 0;
  for (int i = 0; i < frame.features.Size(); ++i) {
    const float z = frame.features.depth_m[i];
    if (z <= 0.0f || z >= options_.th_depth_m) continue;
    const bool tracked = frame.points[i] >= 0 && !frame.outliers[i];
    tracked_close += tracked;
    untracked_close += !tracked;
  }
  const bool need_close = tracked_close < 100 && untracked_close > 70;
  const double ratio = keyframes < 2 ? 0.4 : 0.75;
  // c1a: a keyframe is overdue; c1b: the minimum gap has passed and local mapping is idle (no
  // bundle adjustment pending); c1c: tracking is very weak; c2: weak enough to need one, with
  // enough points to make one.
  const bool c1a = frame.index >= last_kf_frame_ + options_.max_frames_between_keyframes;
  const bool c1b =
      frame.index >= last_kf_frame_ + options_.min_frames_between_keyframes && !pending_bundle_;
  const bool c1c = matches_inliers_ < 0.25 * reference_matches || need_close;
  const bool c2 =
      (matches_inliers_ < ratio * reference_matches || need_close) && matches_inliers_ > 15;
  return (c1a || c1b || c1c) && c2;
}

void OrbTracker::TimeMapping(const std::function<void()>& work) {
  const auto start = std::chrono::steady_clock::now();
  work();
  mapping_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void OrbTracker::RecordPose(const TrackFrame& frame) {
  FramePose pose;
  if (initialised_ && reference_kf_ >= 0) {
    pose.reference = reference_kf_;
    pose.cam_from_ref =
        frame.cam_from_world * map_.keyframes[reference_kf_].cam_from_world.inverse();
  } else {
    pose.cam_from_ref = frame.cam_from_world;
  }
  poses_.push_back(pose);
}

// Temporary points and outliers do not carry over to the next frame (ORB-SLAM2's VO cleanup).
void OrbTracker::CleanForNextFrame(TrackFrame* frame) const {
  for (int i = 0; i < frame->features.Size(); ++i) {
    const int p = frame->points[i];
    if (p == kTempPoint || frame->outliers[i] || (p >= 0 && map_.points[p].bad))
      frame->points[i] = kNoPoint;
    frame->outliers[i] = 0;
  }
}

std::vector<Eigen::Isometry3d> OrbTracker::WorldFromCams() const {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(poses_.size());
  for (const FramePose& pose : poses_) {
    const Eigen::Isometry3d cam_from_world =
        pose.reference < 0 ? pose.cam_from_ref
                           : pose.cam_from_ref * map_.KeyFrameCamFromWorld(pose.reference);
    out.push_back(cam_from_world.inverse());
  }
  return out;
}

}  // namespace codedvo::odometry
