// The ORB backend's map, as ORB-SLAM2 keeps it (Mur-Artal, Montiel and Tardos, "ORB-SLAM",
// IEEE T-RO 2015, section III-B/C; ORB-SLAM2, T-RO 2017): keyframes with their keypoints, map
// points with their observations, and the covisibility graph (an edge between keyframes that
// see at least kCovisibilityMinShared points, weighted by that count). Points and keyframes are
// addressed by index; a removed point is flagged bad, never erased, so indices stay valid. Maps
// are std::map so that every iteration has one order and the backend is deterministic.
// Internal to the orb backend.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "core/image.h"
#include "odometry/intrinsics.h"
#include "odometry/orb_features.h"

namespace codedvo::odometry {

inline constexpr int kNoPoint = -1;    // A keypoint without a map point.
inline constexpr int kTempPoint = -2;  // A keypoint matched to a last-frame depth point.
inline constexpr int kCovisibilityMinShared = 15;

// Keypoints of one frame with their depth, on a grid for area queries.
struct FrameFeatures {
  OrbFeatures orb;
  std::vector<float> depth_m;   // Per keypoint; 0: no valid depth.
  std::vector<double> right_u;  // Per keypoint u - bf / depth (virtual right image); -1: none.
  double cell_px = 10.0;
  int grid_cols = 0, grid_rows = 0;
  std::vector<std::vector<int>> cells;  // Keypoint indices per cell, row-major.

  int Size() const { return static_cast<int>(orb.keypoints.size()); }
  // Keypoints within radius_px (square window, as ORB-SLAM2) of (x, y) whose level is in
  // [min_level, max_level] (max_level < 0: any), in ascending index order.
  std::vector<int> InArea(double x, double y, double radius_px, int min_level, int max_level) const;
};

// The features with depth sampled at each keypoint's nearest pixel (0 if invalid; repaired by
// RepairedDepthAt if depth_outlier_deviation > 0), right_u from bf (virtual baseline times fx),
// and the grid.
FrameFeatures MakeFrameFeatures(OrbFeatures orb, const Image& depth_m, const Intrinsics& k,
                                double bf, double depth_outlier_deviation);

struct MapPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // point_in_world, metres.
  OrbDescriptor descriptor{};                          // The most central of its observations.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    // Mean unit viewing direction, world.
  double min_distance_m = 0, max_distance_m = 0;       // Distances its level scales allow.
  std::map<int, int> observations;                     // Keyframe -> keypoint index.
  int observation_weight = 0;  // 2 per keypoint with depth, 1 without (ORB-SLAM2's count).
  int first_keyframe = 0;
  bool descriptor_stale = true;  // Observations changed since the descriptor was chosen.
  int visible = 1, found = 1;    // Frames it was predicted in view / matched in.
  bool bad = false;
  int last_seen_frame = -1;  // Frame in which it was last matched or tested.
  int local_map_frame = -1;  // Frame for which it was last added to the local map.
};

struct KeyFrame {
  int frame = 0;  // Input frame index.
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  FrameFeatures features;
  std::vector<int> points;          // Per keypoint: map point index or kNoPoint.
  std::map<int, int> covisibility;  // Keyframe -> shared points (>= kCovisibilityMinShared).
  int local_frame = -1;             // Frame for which it was last added to the local map.
  bool bad = false;                 // Culled as redundant: it sees no point and has no edge.
  int parent = -1;                  // Culled: the keyframe its pose now follows.
  Eigen::Isometry3d cam_from_parent = Eigen::Isometry3d::Identity();  // Fixed at culling.
  Eigen::Vector3d Centre() const { return cam_from_world.inverse().translation(); }
};

// The keypoints of f with depth, nearest first (ties: lower index), as (depth, index).
std::vector<std::pair<float, int>> KeypointsByDepth(const FrameFeatures& f);

struct OrbMap {
  std::vector<KeyFrame> keyframes;
  std::vector<MapPoint> points;
  std::vector<double> level_scales;  // s^l.

  // Appends a keyframe of input frame `frame` with features f, seeing no point yet; returns
  // its index.
  int AddKeyFrame(int frame, const Eigen::Isometry3d& cam_from_world, const FrameFeatures& f);
  // Records that keyframe kf's keypoint sees point p.
  void AddObservation(int p, int kf, int keypoint);
  // Removes it; a point left with observation_weight <= 2 becomes bad (and loses the rest).
  void EraseObservation(int p, int kf);
  // Flags p bad and removes its observations from the keyframes.
  void SetBad(int p);
  // Moves p's observations to q (unless q is seen by the same keyframe) and flags p bad.
  void Replace(int p, int q);
  // Recomputes p's normal and distance range from its observations, and its descriptor (least
  // median Hamming distance to the others) if they changed since.
  void UpdatePoint(int p);
  // Recomputes p's descriptor only.
  void UpdateDescriptor(int p);
  // Whether over 90 % of the points of kf's close keypoints (depth in (0, th_depth_m]) are
  // each seen by at least three other keyframes at the same, a finer or the next coarser level
  // (ORB-SLAM2's KeyFrameCulling test).
  bool IsRedundant(int kf, double th_depth_m) const;
  // Culls keyframe kf: erases its observations and edges; from then on its pose follows
  // parent's, as it was at culling (ORB-SLAM2's KeyFrame::SetBadFlag).
  void SetKeyFrameBad(int kf, int parent);
  // The pose of keyframe kf, through its parents if it was culled.
  Eigen::Isometry3d KeyFrameCamFromWorld(int kf) const;
  // Recomputes kf's covisibility edges (both directions).
  void UpdateConnections(int kf);
  // kf's neighbours by decreasing weight (ties: lower index first), at most n (n < 0: all).
  std::vector<int> BestCovisibles(int kf, int n) const;
  // Pyramid level at which p, seen from distance_m, should be found (ORB-SLAM2's
  // PredictScale).
  int PredictLevel(int p, double distance_m) const;
  bool Usable(int p) const { return p >= 0 && !points[p].bad; }
};

}  // namespace codedvo::odometry
