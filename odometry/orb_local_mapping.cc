// Keyframe insertion and local mapping of the ORB backend (ORB-SLAM2's CreateNewKeyFrame and
// LocalMapping: point culling, neighbour fusion, local bundle adjustment), run inline after
// the tracking of the frame that made the keyframe; see orb_tracker.h.
#include <algorithm>
#include <chrono>
#include <future>
#include <memory>
#include <set>
#include <utility>

#include "odometry/bundle_adjuster.h"
#include "odometry/orb_tracker.h"

namespace codedvo::odometry {
namespace {

constexpr int kMinPointsPerKeyFrame = 100;  // Points from depth made beyond ThDepth at least.

}  // namespace

int OrbTracker::AddPointFromDepth(int kf, int keypoint) {
  const KeyFrame& keyframe = map_.keyframes[kf];
  const OrbKeypoint& kp = keyframe.features.orb.keypoints[keypoint];
  MapPoint point;
  point.position = keyframe.cam_from_world.inverse() *
                   k_.BackProject(kp.x, kp.y, keyframe.features.depth_m[keypoint]);
  point.first_keyframe = kf;
  const int p = static_cast<int>(map_.points.size());
  map_.points.push_back(std::move(point));
  map_.AddObservation(p, kf, keypoint);
  map_.UpdatePoint(p);
  return p;
}

// The frame becomes a keyframe; its close keypoints without a map point get one from their
// depth, the closest first, and at least kMinPointsPerKeyFrame of them (ORB-SLAM2's RGB-D
// CreateNewKeyFrame). Then local mapping runs on it. Returns the keyframe's index.
int OrbTracker::CreateKeyFrame(TrackFrame* frame) {
  TimeMapping([this] { FinishLocalBundle(); });  // The previous keyframe's, before the map changes.
  const int id = map_.AddKeyFrame(frame->index, frame->cam_from_world, frame->features);
  // Matched points (outliers too: bundle adjustment decides about them, as ORB-SLAM2).
  for (int i = 0; i < frame->features.Size(); ++i)
    if (map_.Usable(frame->points[i])) map_.AddObservation(frame->points[i], id, i);
  int made = 0;
  for (const auto& [z, i] : KeypointsByDepth(frame->features)) {
    if (map_.keyframes[id].points[i] == kNoPoint) {
      frame->points[i] = AddPointFromDepth(id, i);
      frame->outliers[i] = 0;
      recent_points_.push_back(frame->points[i]);
    }
    ++made;
    if (z > options_.th_depth_m && made > kMinPointsPerKeyFrame) break;
  }
  reference_kf_ = id;
  last_kf_frame_ = frame->index;
  TimeMapping([this, id] { ProcessNewKeyFrame(id); });
  return id;
}

void OrbTracker::ProcessNewKeyFrame(int kf) {
  for (int p : map_.keyframes[kf].points)
    if (map_.Usable(p)) map_.UpdatePoint(p);
  map_.UpdateConnections(kf);
  CullRecentPoints(kf);
  CreateNewMapPoints(kf);
  FuseWithNeighbours(kf);
  if (options_.local_bundle_adjustment)
    StartLocalBundle(kf);
  else if (options_.cull_keyframes)
    CullKeyFrames(kf);
}

// Recent points found in under a quarter of the frames that should have seen them, or seen
// by at most one keyframe with depth two keyframes later, are removed; after three keyframes
// a point is no longer recent (ORB-SLAM2's MapPointCulling).
void OrbTracker::CullRecentPoints(int kf) {
  std::vector<int> kept;
  for (int p : recent_points_) {
    MapPoint& point = map_.points[p];
    if (point.bad) continue;
    const int age = kf - point.first_keyframe;
    if (point.found < 0.25 * point.visible || (age >= 2 && point.observation_weight <= 3)) {
      map_.SetBad(p);
    } else if (age < 3) {
      kept.push_back(p);
    }
  }
  recent_points_ = std::move(kept);
}

// Fuses kf's points into its neighbours (10 best, and their 5 best) and theirs into kf
// (ORB-SLAM2's SearchInNeighbors), then refreshes kf's points and links.
void OrbTracker::FuseWithNeighbours(int kf) {
  std::vector<int> targets;
  std::set<int> seen = {kf};
  for (int n : map_.BestCovisibles(kf, 10))
    if (seen.insert(n).second) targets.push_back(n);
  const size_t first_ring = targets.size();
  for (size_t j = 0; j < first_ring; ++j)
    for (int n : map_.BestCovisibles(targets[j], 5))
      if (seen.insert(n).second) targets.push_back(n);
  for (int t : targets) {
    std::vector<int> points;
    for (int p : map_.keyframes[kf].points)
      if (map_.Usable(p)) points.push_back(p);
    FuseIntoKeyFrame(t, points, k_, bf_, &map_);
  }
  std::vector<int> candidates;
  std::set<int> added;
  for (int t : targets)
    for (int p : map_.keyframes[t].points)
      if (map_.Usable(p) && added.insert(p).second) candidates.push_back(p);
  FuseIntoKeyFrame(kf, candidates, k_, bf_, &map_);
  for (int p : map_.keyframes[kf].points)
    if (map_.Usable(p)) map_.UpdatePoint(p);
  map_.UpdateConnections(kf);
}

// Bundle adjustment of kf and its covisible keyframes (at most max_local_keyframes) over the
// points they see, the other keyframes that see those points held fixed, and the first
// keyframe since the last restart always held (it anchors the map). Outlier observations are
// erased (ORB-SLAM2's LocalBundleAdjustment). The problem is a copy of the map's state: it is
// solved on a worker thread when the tracker has one, while the next frames are tracked
// against the map as it was, and applied by FinishLocalBundle.
void OrbTracker::StartLocalBundle(int kf) {
  auto pending = std::make_unique<PendingBundle>();
  BuildLocalBundle(kf, pending.get());
  if (pending->problem.cam_from_world.size() < 2) {
    if (options_.cull_keyframes) CullKeyFrames(kf);
    return;
  }
  BundleProblem* problem = &pending->problem;
  pending->outliers =
      std::async(concurrent_mapping_ ? std::launch::async : std::launch::deferred,
                 [problem, k = k_, bf = bf_] { return AdjustBundle(problem, k, bf, {}); });
  pending->started_frame = frames_ - 1;
  pending_bundle_ = std::move(pending);
}

void OrbTracker::BuildLocalBundle(int kf, PendingBundle* pending) const {
  std::vector<int> local = {kf};
  for (int n : map_.BestCovisibles(kf, options_.max_local_keyframes))
    local.push_back(n);
  if (local.size() < 2) return;
  pending->kf = kf;
  std::map<int, int>& camera_of = pending->camera_of;
  BundleProblem& problem = pending->problem;
  for (int k : local) {
    camera_of[k] = static_cast<int>(problem.cam_from_world.size());
    problem.cam_from_world.push_back(map_.keyframes[k].cam_from_world);
    problem.fixed.push_back(k == first_kf_);
  }
  std::set<int> in_problem;
  for (int k : local)
    for (int p : map_.keyframes[k].points)
      if (map_.Usable(p) && in_problem.insert(p).second) pending->points.push_back(p);
  for (size_t j = 0; j < pending->points.size(); ++j) {
    const MapPoint& point = map_.points[pending->points[j]];
    problem.point_in_world.push_back(point.position);
    for (const auto& [k, keypoint] : point.observations) {
      if (!camera_of.count(k)) {
        camera_of[k] = static_cast<int>(problem.cam_from_world.size());
        problem.cam_from_world.push_back(map_.keyframes[k].cam_from_world);
        problem.fixed.push_back(1);
      }
      const FrameFeatures& f = map_.keyframes[k].features;
      const OrbKeypoint& kp = f.orb.keypoints[keypoint];
      const double s = f.orb.level_scales[kp.level];
      problem.observations.push_back({camera_of[k], static_cast<int>(j),
                                      Eigen::Vector2d(kp.x, kp.y), f.right_u[keypoint],
                                      1.0 / (s * s)});
      pending->observed.emplace_back(pending->points[j], k);
    }
  }
}

// Waits for the pending adjustment, writes its keyframes and points into the map, erases its
// outlier observations, then culls redundant keyframes around its keyframe. Tracking only
// reads positions and counts between the start and here, so the indices still hold; a point
// fused away since is bad and keeps no observation.
void OrbTracker::FinishLocalBundle() {
  if (!pending_bundle_) return;
  const std::unique_ptr<PendingBundle> pending = std::move(pending_bundle_);
  const std::vector<uint8_t> outlier = pending->outliers.get();
  const BundleProblem& problem = pending->problem;
  for (const auto& [k, camera] : pending->camera_of)
    if (!problem.fixed[camera]) map_.keyframes[k].cam_from_world = problem.cam_from_world[camera];
  for (size_t j = 0; j < pending->points.size(); ++j)
    map_.points[pending->points[j]].position = problem.point_in_world[j];
  for (size_t o = 0; o < outlier.size(); ++o)
    if (outlier[o] && map_.Usable(pending->observed[o].first))
      map_.EraseObservation(pending->observed[o].first, pending->observed[o].second);
  for (int p : pending->points)
    if (map_.Usable(p)) map_.UpdatePoint(p);
  if (options_.cull_keyframes) CullKeyFrames(pending->kf);
}

// kf's covisible keyframes (not the first since the restart) that OrbMap::IsRedundant finds
// redundant are culled; their poses follow their strongest neighbour (ORB-SLAM2's
// KeyFrameCulling, which uses the spanning-tree parent).
void OrbTracker::CullKeyFrames(int kf) {
  for (int c : map_.BestCovisibles(kf, -1)) {
    if (c == first_kf_ || !map_.IsRedundant(c, options_.th_depth_m)) continue;
    const std::vector<int> best = map_.BestCovisibles(c, 1);
    const int parent = best.empty() ? kf : best.front();
    map_.SetKeyFrameBad(c, parent);
    // The next frame may match against the reference keyframe before the local map picks a
    // new one (TrackReferenceKeyFrame): a culled one has no points left to match.
    if (reference_kf_ == c) reference_kf_ = parent;
    ++culled_keyframes_;
  }
}

}  // namespace codedvo::odometry
