// The ORB backend's map; see orb_map.h.
#include "odometry/orb_map.h"

#include <algorithm>
#include <cmath>

#include "odometry/depth_filter.h"

namespace codedvo::odometry {

FrameFeatures MakeFrameFeatures(OrbFeatures orb, const Image& depth_m, const Intrinsics& k,
                                double bf, double depth_outlier_deviation) {
  FrameFeatures f;
  f.orb = std::move(orb);
  const int n = f.Size();
  f.depth_m.assign(n, 0.0f);
  f.right_u.assign(n, -1.0);
  f.grid_cols = static_cast<int>(std::ceil(k.width / f.cell_px));
  f.grid_rows = static_cast<int>(std::ceil(k.height / f.cell_px));
  f.cells.assign(static_cast<size_t>(f.grid_cols) * f.grid_rows, {});
  for (int i = 0; i < n; ++i) {
    const OrbKeypoint& kp = f.orb.keypoints[i];
    const int x = std::clamp(static_cast<int>(std::lround(kp.x)), 0, depth_m.width - 1);
    const int y = std::clamp(static_cast<int>(std::lround(kp.y)), 0, depth_m.height - 1);
    const float z = depth_outlier_deviation > 0
                        ? RepairedDepthAt(depth_m, x, y, depth_outlier_deviation)
                        : depth_m.At(x, y);
    if (z > 0.0f) {
      f.depth_m[i] = z;
      f.right_u[i] = kp.x - bf / z;
    }
    const int cx = std::clamp(static_cast<int>(kp.x / f.cell_px), 0, f.grid_cols - 1);
    const int cy = std::clamp(static_cast<int>(kp.y / f.cell_px), 0, f.grid_rows - 1);
    f.cells[static_cast<size_t>(cy) * f.grid_cols + cx].push_back(i);
  }
  return f;
}

std::vector<int> FrameFeatures::InArea(double x, double y, double radius_px, int min_level,
                                       int max_level) const {
  std::vector<int> found;
  const int x0 = std::max(0, static_cast<int>(std::floor((x - radius_px) / cell_px)));
  const int x1 = std::min(grid_cols - 1, static_cast<int>(std::floor((x + radius_px) / cell_px)));
  const int y0 = std::max(0, static_cast<int>(std::floor((y - radius_px) / cell_px)));
  const int y1 = std::min(grid_rows - 1, static_cast<int>(std::floor((y + radius_px) / cell_px)));
  for (int cy = y0; cy <= y1; ++cy)
    for (int cx = x0; cx <= x1; ++cx)
      for (int i : cells[static_cast<size_t>(cy) * grid_cols + cx]) {
        const OrbKeypoint& kp = orb.keypoints[i];
        if (kp.level < min_level || (max_level >= 0 && kp.level > max_level)) continue;
        if (std::abs(kp.x - x) <= radius_px && std::abs(kp.y - y) <= radius_px) found.push_back(i);
      }
  std::sort(found.begin(), found.end());
  return found;
}

std::vector<std::pair<float, int>> KeypointsByDepth(const FrameFeatures& f) {
  std::vector<std::pair<float, int>> by_depth;
  for (int i = 0; i < f.Size(); ++i)
    if (f.depth_m[i] > 0.0f) by_depth.emplace_back(f.depth_m[i], i);
  std::sort(by_depth.begin(), by_depth.end());
  return by_depth;
}

int OrbMap::AddKeyFrame(int frame, const Eigen::Isometry3d& cam_from_world,
                        const FrameFeatures& f) {
  KeyFrame kf;
  kf.frame = frame;
  kf.cam_from_world = cam_from_world;
  kf.features = f;
  kf.points.assign(f.Size(), kNoPoint);
  keyframes.push_back(std::move(kf));
  return static_cast<int>(keyframes.size()) - 1;
}

void OrbMap::AddObservation(int p, int kf, int keypoint) {
  MapPoint& point = points[p];
  if (!point.observations.emplace(kf, keypoint).second) return;
  point.descriptor_stale = true;
  point.observation_weight += keyframes[kf].features.right_u[keypoint] >= 0 ? 2 : 1;
  keyframes[kf].points[keypoint] = p;
}

void OrbMap::EraseObservation(int p, int kf) {
  MapPoint& point = points[p];
  const auto it = point.observations.find(kf);
  if (it == point.observations.end()) return;
  KeyFrame& keyframe = keyframes[kf];
  point.observation_weight -= keyframe.features.right_u[it->second] >= 0 ? 2 : 1;
  keyframe.points[it->second] = kNoPoint;
  point.observations.erase(it);
  point.descriptor_stale = true;
  if (point.observation_weight <= 2) SetBad(p);
}

void OrbMap::SetBad(int p) {
  MapPoint& point = points[p];
  point.bad = true;
  for (const auto& [kf, keypoint] : point.observations)
    keyframes[kf].points[keypoint] = kNoPoint;
  point.observations.clear();
  point.observation_weight = 0;
}

void OrbMap::Replace(int p, int q) {
  if (p == q || points[p].bad) return;
  const std::map<int, int> moved = points[p].observations;
  for (const auto& [kf, keypoint] : moved) {
    keyframes[kf].points[keypoint] = kNoPoint;
    if (!points[q].observations.count(kf)) AddObservation(q, kf, keypoint);
  }
  points[q].visible += points[p].visible;
  points[q].found += points[p].found;
  points[p].observations.clear();
  points[p].bad = true;
  points[p].observation_weight = 0;
  UpdatePoint(q);
}

void OrbMap::UpdatePoint(int p) {
  MapPoint& point = points[p];
  if (point.bad || point.observations.empty()) return;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (const auto& [kf, keypoint] : point.observations)
    normal += (point.position - keyframes[kf].Centre()).normalized();
  point.normal = normal.normalized();
  // The reference is the first keyframe that sees it, as ORB-SLAM2.
  const auto& [ref_kf, ref_keypoint] = *point.observations.begin();
  const double distance = (point.position - keyframes[ref_kf].Centre()).norm();
  const int level = keyframes[ref_kf].features.orb.keypoints[ref_keypoint].level;
  point.max_distance_m = distance * level_scales[level];
  point.min_distance_m = point.max_distance_m / level_scales.back();
  if (point.descriptor_stale) UpdateDescriptor(p);
}

void OrbMap::UpdateDescriptor(int p) {
  MapPoint& point = points[p];
  std::vector<const OrbDescriptor*> descriptors;
  for (const auto& [kf, keypoint] : point.observations)
    descriptors.push_back(&keyframes[kf].features.orb.descriptors[keypoint]);
  const size_t n = descriptors.size();
  std::vector<int> distances(n * n);
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      distances[i * n + j] = distances[j * n + i] =
          HammingDistance(*descriptors[i], *descriptors[j]);
  int best_median = 257;
  for (size_t i = 0; i < n; ++i) {
    const auto row = distances.begin() + static_cast<std::ptrdiff_t>(i * n);
    std::nth_element(row, row + (n - 1) / 2, row + static_cast<std::ptrdiff_t>(n));
    const int median = row[(n - 1) / 2];
    if (median < best_median) {
      best_median = median;
      point.descriptor = *descriptors[i];
    }
  }
  point.descriptor_stale = false;
}

bool OrbMap::IsRedundant(int kf, double th_depth_m) const {
  constexpr int kMinOtherObservations = 3;
  const KeyFrame& keyframe = keyframes[kf];
  int counted = 0, redundant = 0;
  for (int i = 0; i < keyframe.features.Size(); ++i) {
    const int p = keyframe.points[i];
    const float z = keyframe.features.depth_m[i];
    if (!Usable(p) || z <= 0.0f || z > th_depth_m) continue;
    ++counted;
    // ORB-SLAM2 looks further only at points with more than three (weighted) observations.
    if (points[p].observation_weight <= kMinOtherObservations) continue;
    const int level = keyframe.features.orb.keypoints[i].level;
    int others = 0;
    for (const auto& [other, keypoint] : points[p].observations) {
      if (other == kf) continue;
      others += keyframes[other].features.orb.keypoints[keypoint].level <= level + 1;
      if (others >= kMinOtherObservations) break;
    }
    redundant += others >= kMinOtherObservations;
  }
  return redundant > 0.9 * counted;
}

void OrbMap::SetKeyFrameBad(int kf, int parent) {
  KeyFrame& keyframe = keyframes[kf];
  for (int p : std::vector<int>(keyframe.points))
    if (Usable(p)) EraseObservation(p, kf);
  for (const auto& [other, weight] : keyframe.covisibility)
    keyframes[other].covisibility.erase(kf);
  keyframe.covisibility.clear();
  keyframe.bad = true;
  keyframe.parent = parent;
  keyframe.cam_from_parent = keyframe.cam_from_world * keyframes[parent].cam_from_world.inverse();
}

Eigen::Isometry3d OrbMap::KeyFrameCamFromWorld(int kf) const {
  Eigen::Isometry3d cam_from_world = Eigen::Isometry3d::Identity();
  for (; keyframes[kf].bad; kf = keyframes[kf].parent)
    cam_from_world = cam_from_world * keyframes[kf].cam_from_parent;
  return cam_from_world * keyframes[kf].cam_from_world;
}

void OrbMap::UpdateConnections(int kf) {
  std::map<int, int> shared;
  for (int p : keyframes[kf].points)
    if (Usable(p))
      for (const auto& [other, keypoint] : points[p].observations)
        if (other != kf) ++shared[other];
  for (const auto& [other, weight] : keyframes[kf].covisibility)
    keyframes[other].covisibility.erase(kf);
  keyframes[kf].covisibility.clear();
  int best = -1, best_weight = 0;
  for (const auto& [other, weight] : shared) {
    if (weight > best_weight) best = other, best_weight = weight;
    if (weight < kCovisibilityMinShared) continue;
    keyframes[kf].covisibility[other] = weight;
    keyframes[other].covisibility[kf] = weight;
  }
  // Keep the strongest link even below the threshold, so the graph stays connected.
  if (keyframes[kf].covisibility.empty() && best >= 0) {
    keyframes[kf].covisibility[best] = best_weight;
    keyframes[best].covisibility[kf] = best_weight;
  }
}

std::vector<int> OrbMap::BestCovisibles(int kf, int n) const {
  std::vector<std::pair<int, int>> ranked;  // (-weight, keyframe)
  for (const auto& [other, weight] : keyframes[kf].covisibility)
    ranked.emplace_back(-weight, other);
  std::sort(ranked.begin(), ranked.end());
  std::vector<int> best;
  for (const auto& [weight, other] : ranked) {
    if (n >= 0 && static_cast<int>(best.size()) >= n) break;
    best.push_back(other);
  }
  return best;
}

int OrbMap::PredictLevel(int p, double distance_m) const {
  const double ratio = points[p].max_distance_m / distance_m;
  const int levels = static_cast<int>(level_scales.size());
  const double log_scale = std::log(level_scales.size() > 1 ? level_scales[1] : 1.2);
  const int level = static_cast<int>(std::ceil(std::log(ratio) / log_scale));
  return std::clamp(level, 0, levels - 1);
}

}  // namespace codedvo::odometry
