// Descriptor matching of the ORB backend; see orb_matcher.h.
#include "odometry/orb_matcher.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace codedvo::odometry {
namespace {

// Histogram of keypoint rotation differences: a correct set of matches between two frames
// shares one rotation, so matches outside the three strongest bins are dropped.
class RotationHistogram {
 public:
  void Add(float from_deg, float to_deg, int keypoint) {
    float d = from_deg - to_deg;
    if (d < 0) d += 360.0f;
    const int bin = std::min(kBins - 1, static_cast<int>(d * kBins / 360.0f));
    bins_[bin].push_back(keypoint);
  }
  // Keypoints in bins other than the three strongest (a bin under a tenth of the strongest
  // does not count), in ascending order.
  std::vector<int> Rejected() const {
    std::array<int, kBins> order;
    for (int b = 0; b < kBins; ++b)
      order[b] = b;
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return bins_[a].size() > bins_[b].size(); });
    const size_t strongest = bins_[order[0]].size();
    std::vector<int> rejected;
    for (int r = 0; r < kBins; ++r) {
      const auto& bin = bins_[order[r]];
      if (r < 3 && 10 * bin.size() >= strongest) continue;
      rejected.insert(rejected.end(), bin.begin(), bin.end());
    }
    std::sort(rejected.begin(), rejected.end());
    return rejected;
  }

 private:
  static constexpr int kBins = 30;
  std::array<std::vector<int>, kBins> bins_;
};

void Unmatch(int i, TrackFrame* frame) {
  frame->points[i] = kNoPoint;
}

// Whether keypoint i of the frame already holds a map point with observations (those are not
// matched again).
bool Taken(const TrackFrame& frame, const OrbMap& map, int i) {
  const int p = frame.points[i];
  return p == kTempPoint || (map.Usable(p) && !map.points[p].observations.empty());
}

}  // namespace

TrackFrame::TrackFrame(int frame_index, FrameFeatures f)
    : index(frame_index), features(std::move(f)) {
  const size_t n = features.orb.keypoints.size();
  points.assign(n, kNoPoint);
  temp_points.assign(n, Eigen::Vector3d::Zero());
  temp_descriptors.assign(n, OrbDescriptor{});
  outliers.assign(n, 0);
}

Eigen::Vector3d TrackFrame::PointOf(int i, const OrbMap& map) const {
  return points[i] == kTempPoint ? temp_points[i] : map.points[points[i]].position;
}

int MatchLastFrame(const TrackFrame& last, const OrbMap& map, const Intrinsics& k, double bf,
                   double window_px, TrackFrame* current) {
  const Eigen::Vector3d current_in_last = last.cam_from_world * current->Centre();
  const double baseline_m = bf / k.fx;
  const bool forward = current_in_last.z() > baseline_m;
  const bool backward = -current_in_last.z() > baseline_m;
  const auto& scales = last.features.orb.level_scales;
  const int top_level = static_cast<int>(scales.size()) - 1;
  RotationHistogram histogram;
  int matches = 0;
  for (int i = 0; i < last.features.Size(); ++i) {
    const int p = last.points[i];
    if (p == kNoPoint || last.outliers[i] || (p >= 0 && map.points[p].bad)) continue;
    const Eigen::Vector3d world = last.PointOf(i, map);
    const Eigen::Vector3d in_cam = current->cam_from_world * world;
    if (in_cam.z() <= 0) continue;
    const Eigen::Vector2d px = k.Project(in_cam);
    if (!k.Contains(px)) continue;
    const int level = last.features.orb.keypoints[i].level;
    const double radius = window_px * scales[level];
    const int min_level = backward ? 0 : forward ? level : std::max(0, level - 1);
    const int max_level = forward ? top_level : backward ? level : level + 1;
    const OrbDescriptor& d = p == kTempPoint ? last.temp_descriptors[i] : map.points[p].descriptor;
    const double right_u = px.x() - bf / in_cam.z();
    int best = kMatchHigh + 1, best_index = -1;
    for (int j : current->features.InArea(px.x(), px.y(), radius, min_level, max_level)) {
      if (Taken(*current, map, j)) continue;
      const double r = current->features.right_u[j];
      if (r >= 0 && std::abs(right_u - r) > radius) continue;
      const int distance = HammingDistance(d, current->features.orb.descriptors[j]);
      if (distance < best) best = distance, best_index = j;
    }
    if (best_index < 0) continue;
    current->points[best_index] = p;
    if (p == kTempPoint) {
      current->temp_points[best_index] = world;
      current->temp_descriptors[best_index] = d;
    }
    histogram.Add(last.features.orb.keypoints[i].angle_deg,
                  current->features.orb.keypoints[best_index].angle_deg, best_index);
    ++matches;
  }
  for (int j : histogram.Rejected()) {
    Unmatch(j, current);
    --matches;
  }
  return matches;
}

bool ProjectInFrustum(const OrbMap& map, int p, const Eigen::Isometry3d& cam_from_world,
                      const Intrinsics& k, double bf, ProjectedPoint* projected) {
  const MapPoint& point = map.points[p];
  const Eigen::Vector3d in_cam = cam_from_world * point.position;
  if (in_cam.z() <= 0) return false;
  const Eigen::Vector2d px = k.Project(in_cam);
  if (!k.Contains(px)) return false;
  const Eigen::Vector3d ray = point.position - cam_from_world.inverse().translation();
  const double distance = ray.norm();
  if (distance < 0.8 * point.min_distance_m || distance > 1.2 * point.max_distance_m) return false;
  const double view_cos = ray.dot(point.normal) / distance;
  if (view_cos < 0.5) return false;
  *projected = {p, px, px.x() - bf / in_cam.z(), map.PredictLevel(p, distance), view_cos};
  return true;
}

int MatchLocalPoints(const std::vector<ProjectedPoint>& projected, const OrbMap& map,
                     double window_px, TrackFrame* current) {
  const auto& scales = current->features.orb.level_scales;
  int matches = 0;
  for (const ProjectedPoint& pp : projected) {
    const double radius = window_px * (pp.view_cos > 0.998 ? 2.5 : 4.0) * scales[pp.level];
    int best = 257, second = 257, best_level = -1, second_level = -1, best_index = -1;
    for (int j :
         current->features.InArea(pp.pixel.x(), pp.pixel.y(), radius, pp.level - 1, pp.level)) {
      if (Taken(*current, map, j)) continue;
      const double r = current->features.right_u[j];
      if (r >= 0 && std::abs(pp.right_u - r) > radius) continue;
      const int distance =
          HammingDistance(map.points[pp.point].descriptor, current->features.orb.descriptors[j]);
      const int level = current->features.orb.keypoints[j].level;
      if (distance < best) {
        second = best, second_level = best_level;
        best = distance, best_level = level, best_index = j;
      } else if (distance < second) {
        second = distance, second_level = level;
      }
    }
    if (best_index < 0 || best > kMatchHigh) continue;
    if (best_level == second_level && best > 0.8 * second) continue;
    current->points[best_index] = pp.point;
    ++matches;
  }
  return matches;
}

int MatchKeyFrameByDescriptor(const KeyFrame& kf, const OrbMap& map, TrackFrame* current) {
  std::vector<int> kf_keypoints;
  for (int i = 0; i < kf.features.Size(); ++i)
    if (map.Usable(kf.points[i])) kf_keypoints.push_back(i);
  std::vector<int> best_for_point(map.points.size(), 257);  // One keypoint per point.
  std::vector<int> chosen(current->features.Size(), -1);
  for (int j = 0; j < current->features.Size(); ++j) {
    int best = 257, second = 257, best_i = -1;
    for (int i : kf_keypoints) {
      const int d =
          HammingDistance(kf.features.orb.descriptors[i], current->features.orb.descriptors[j]);
      if (d < best)
        second = best, best = d, best_i = i;
      else if (d < second)
        second = d;
    }
    if (best_i < 0 || best > kMatchLow || best > 0.7 * second) continue;
    const int p = kf.points[best_i];
    if (best >= best_for_point[p]) continue;
    best_for_point[p] = best;
    chosen[j] = best_i;
  }
  RotationHistogram histogram;
  int matches = 0;
  for (int j = 0; j < current->features.Size(); ++j) {
    if (chosen[j] < 0) continue;
    const int p = kf.points[chosen[j]];
    const int d = HammingDistance(kf.features.orb.descriptors[chosen[j]],
                                  current->features.orb.descriptors[j]);
    if (d != best_for_point[p]) continue;  // Another keypoint matched this point better.
    best_for_point[p] = -1;                // Taken: a tie does not match it twice.
    current->points[j] = p;
    histogram.Add(kf.features.orb.keypoints[chosen[j]].angle_deg,
                  current->features.orb.keypoints[j].angle_deg, j);
    ++matches;
  }
  for (int j : histogram.Rejected()) {
    Unmatch(j, current);
    --matches;
  }
  return matches;
}

namespace {

// The keypoint of kf that best matches point p projected at px (right_u: its virtual
// right-image u), or -1.
int BestFuseCandidate(const KeyFrame& kf, const MapPoint& point, const Eigen::Vector2d& px,
                      double right_u, int level, double radius) {
  const FrameFeatures& f = kf.features;
  int best = kMatchLow + 1, best_index = -1;
  for (int j : f.InArea(px.x(), px.y(), radius, level - 1, level)) {
    const OrbKeypoint& kp = f.orb.keypoints[j];
    const double inv_sigma2 = 1.0 / (f.orb.level_scales[kp.level] * f.orb.level_scales[kp.level]);
    const double ex = px.x() - kp.x, ey = px.y() - kp.y;
    double e2 = ex * ex + ey * ey;
    double chi2 = 5.991;
    if (f.right_u[j] >= 0) {
      const double er = right_u - f.right_u[j];
      e2 += er * er;
      chi2 = 7.815;
    }
    if (e2 * inv_sigma2 > chi2) continue;
    const int d = HammingDistance(point.descriptor, f.orb.descriptors[j]);
    if (d < best) best = d, best_index = j;
  }
  return best_index;
}

}  // namespace

int FuseIntoKeyFrame(int kf, const std::vector<int>& points, const Intrinsics& k, double bf,
                     OrbMap* map) {
  int merges = 0;
  for (int p : points) {
    if (!map->Usable(p) || map->points[p].observations.count(kf)) continue;
    ProjectedPoint pp;
    if (!ProjectInFrustum(*map, p, map->keyframes[kf].cam_from_world, k, bf, &pp)) continue;
    const double radius = 3.0 * map->level_scales[pp.level];
    const int j = BestFuseCandidate(map->keyframes[kf], map->points[p], pp.pixel, pp.right_u,
                                    pp.level, radius);
    if (j < 0) continue;
    const int q = map->keyframes[kf].points[j];
    if (map->Usable(q)) {
      if (map->points[q].observation_weight > map->points[p].observation_weight)
        map->Replace(p, q);
      else
        map->Replace(q, p);
    } else {
      map->AddObservation(p, kf, j);
    }
    ++merges;
  }
  return merges;
}

namespace {

// The fundamental matrix taking camera 1's pixels to epipolar lines in camera 2's:
// F = K^-T [t]x R K^-1, with (R, t) = cam2_from_cam1.
Eigen::Matrix3d Fundamental(const Eigen::Isometry3d& cam2_from_cam1, const Intrinsics& k) {
  const Eigen::Vector3d t = cam2_from_cam1.translation();
  Eigen::Matrix3d t_cross;
  t_cross << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  Eigen::Matrix3d k_inv;
  k_inv << 1 / k.fx, 0, -k.cx / k.fx, 0, 1 / k.fy, -k.cy / k.fy, 0, 0, 1;
  return k_inv.transpose() * t_cross * cam2_from_cam1.linear() * k_inv;
}

// Squared distance, pixels^2, of (x, y) from the line l (a x + b y + c = 0).
double LineDistance2(const Eigen::Vector3d& l, double x, double y) {
  const double num = l.x() * x + l.y() * y + l.z();
  return num * num / (l.x() * l.x() + l.y() * l.y());
}

}  // namespace

std::vector<std::pair<int, int>> MatchForTriangulation(const KeyFrame& kf1, const KeyFrame& kf2,
                                                       const Intrinsics& k, double window_px) {
  const Eigen::Isometry3d cam2_from_cam1 = kf2.cam_from_world * kf1.cam_from_world.inverse();
  const Eigen::Matrix3d f12 = Fundamental(cam2_from_cam1, k);
  const FrameFeatures& f1 = kf1.features;
  const FrameFeatures& f2 = kf2.features;
  const auto& scales = f1.orb.level_scales;
  std::vector<uint8_t> used(f2.Size(), 0);
  std::vector<int> match_of(f1.Size(), -1);
  RotationHistogram histogram;
  for (int i = 0; i < f1.Size(); ++i) {
    if (kf1.points[i] != kNoPoint || f1.depth_m[i] <= 0.0f) continue;
    const OrbKeypoint& kp1 = f1.orb.keypoints[i];
    const Eigen::Vector3d in_cam2 = cam2_from_cam1 * k.BackProject(kp1.x, kp1.y, f1.depth_m[i]);
    if (in_cam2.z() <= 0) continue;
    const Eigen::Vector2d px = k.Project(in_cam2);
    if (!k.Contains(px)) continue;
    const Eigen::Vector3d line = f12 * Eigen::Vector3d(kp1.x, kp1.y, 1.0);
    int best = kMatchLow + 1, best_index = -1;
    for (int j :
         f2.InArea(px.x(), px.y(), window_px * scales[kp1.level], kp1.level - 1, kp1.level + 1)) {
      if (used[j] || kf2.points[j] != kNoPoint) continue;
      const OrbKeypoint& kp2 = f2.orb.keypoints[j];
      const double s2 = scales[kp2.level];
      if (LineDistance2(line, kp2.x, kp2.y) >= 3.84 * s2 * s2) continue;
      const int distance = HammingDistance(f1.orb.descriptors[i], f2.orb.descriptors[j]);
      if (distance < best) best = distance, best_index = j;
    }
    if (best_index < 0) continue;
    used[best_index] = 1;
    match_of[i] = best_index;
    histogram.Add(kp1.angle_deg, f2.orb.keypoints[best_index].angle_deg, i);
  }
  for (int i : histogram.Rejected())
    match_of[i] = -1;
  std::vector<std::pair<int, int>> pairs;
  for (int i = 0; i < f1.Size(); ++i)
    if (match_of[i] >= 0) pairs.emplace_back(i, match_of[i]);
  return pairs;
}

}  // namespace codedvo::odometry
