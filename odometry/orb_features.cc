// ORB features spread as in ORB-SLAM2's extractor; see orb_features.h. OpenCV does the pyramid
// resize, FAST and the rBRIEF bit tests (cv::ORB::compute on keypoints we give it, with our
// angles); the cell grid with its threshold fallback, the quadtree, the intensity-centroid angle
// and the descriptor packing are here.
#include "odometry/orb_features.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"

namespace codedvo::odometry {
namespace {

// No corner closer than this to a level's border (ORB-SLAM2's EDGE_THRESHOLD): the rotated 31 px
// pattern reaches 13 sqrt(2) < 19 px, so cv::ORB reads only pixels of the level image, and its
// border filter (edgeThreshold 19) keeps every corner we give it.
constexpr int kEdge = 19;
constexpr int kMinSide = 2 * kEdge + 1;  // Smallest level side with a pixel to detect in.
constexpr int kFastRadius = 3;           // FAST's circle: no corner within 3 px of its window.
constexpr int kCellPx = 30;              // Target side of a detection cell.
constexpr int kDiscRadius = 15;          // Half the 31 px patch: the orientation disc.
constexpr int kPatchSize = 31;
constexpr double kPi = 3.14159265358979323846;

// n_l = N (1 - 1/s) / (1 - 1/s^L) s^-l rounded, the last level the rest (ORB-SLAM2).
std::vector<int> FeaturesPerLevel(const OrbOptions& o) {
  const double factor = 1.0 / o.scale_factor;
  double share = o.features * (1 - factor) / (1 - std::pow(factor, o.levels));
  std::vector<int> counts(o.levels);
  int sum = 0;
  for (int l = 0; l + 1 < o.levels; ++l) {
    counts[l] = static_cast<int>(std::lround(share));
    sum += counts[l];
    share *= factor;
  }
  counts.back() = std::max(o.features - sum, 0);
  return counts;
}

// Each level resized from the one above it (INTER_LINEAR, as ORB-SLAM2: successive 1/s steps
// alias less than one big step); levels whose side falls below kMinSide stay empty.
std::vector<cv::Mat> BuildPyramid(const cv::Mat& level0, const std::vector<double>& scales) {
  std::vector<cv::Mat> pyramid(scales.size());
  pyramid[0] = level0;
  for (size_t l = 1; l < scales.size(); ++l) {
    const cv::Size size(static_cast<int>(std::lround(level0.cols / scales[l])),
                        static_cast<int>(std::lround(level0.rows / scales[l])));
    if (size.width < kMinSide || size.height < kMinSide) break;
    cv::resize(pyramid[l - 1], pyramid[l], size, 0, 0, cv::INTER_LINEAR);
  }
  return pyramid;
}

// Appends the FAST-9 corners (non-maximum suppression on) of window, in level pixels; found is
// scratch space.
void FastIn(const cv::Mat& image, const cv::Rect& window, int threshold,
            std::vector<cv::KeyPoint>* found, std::vector<cv::KeyPoint>* corners) {
  cv::FAST(image(window), *found, threshold, true);
  for (cv::KeyPoint& kp : *found) {
    kp.pt.x += window.x;
    kp.pt.y += window.y;
    corners->push_back(kp);
  }
}

// The cells of one axis: count cells of about kCellPx over [kEdge, length - kEdge), cell i
// from begin[i] to begin[i + 1]; cell_of[x] is the cell of coordinate x.
struct CellAxis {
  int count = 1;
  std::vector<int> begin, cell_of;
  explicit CellAxis(int length) : cell_of(length, 0) {
    const int span = length - 2 * kEdge;
    count = std::max(1, span / kCellPx);
    for (int i = 0; i <= count; ++i)
      begin.push_back(kEdge + i * span / count);
    for (int i = 0; i < count; ++i)
      for (int x = begin[i]; x < begin[i + 1]; ++x)
        cell_of[x] = i;
  }
};

// Corners of one level in [kEdge, side - kEdge): FAST at fast_threshold over the whole area
// (one call instead of one per cell, so it stays cheap), then again at min_fast_threshold in
// each cell that got none, so low-contrast regions still get corners (ORB-SLAM2's fallback).
// FAST at `threshold` in the cells of the grid that hold no corner yet.
void FillEmptyCells(const cv::Mat& image, int threshold, std::vector<cv::KeyPoint>* corners) {
  const CellAxis cols(image.cols), rows(image.rows);
  std::vector<char> occupied(static_cast<size_t>(cols.count) * rows.count, 0);
  for (const cv::KeyPoint& kp : *corners)
    occupied[static_cast<size_t>(rows.cell_of[static_cast<int>(kp.pt.y)]) * cols.count +
             cols.cell_of[static_cast<int>(kp.pt.x)]] = 1;
  std::vector<cv::KeyPoint> found;
  for (int cy = 0; cy < rows.count; ++cy)
    for (int cx = 0; cx < cols.count; ++cx) {
      if (occupied[static_cast<size_t>(cy) * cols.count + cx]) continue;
      // The window reaches kFastRadius past the cell, so FAST can find corners on its edge.
      const int x0 = cols.begin[cx] - kFastRadius, y0 = rows.begin[cy] - kFastRadius;
      const int x1 = cols.begin[cx + 1] + kFastRadius, y1 = rows.begin[cy + 1] + kFastRadius;
      FastIn(image, cv::Rect(x0, y0, x1 - x0, y1 - y0), threshold, &found, corners);
    }
}

// Corners of one level: FAST at fast_threshold, then min_fast_threshold in empty cells, then,
// only while the level is still short of its `target` corners, lowest_fast_threshold in the
// cells still empty (on a textured image that pass would only add noise corners on plain walls:
// it cost the builtin corridor 21 -> 37 mm ATE; coded frames need it).
std::vector<cv::KeyPoint> DetectCorners(const cv::Mat& image, const OrbOptions& o, int target) {
  // Room for a corner per 16 pixels, about what rich textures give: cv::FAST pushes back one by
  // one, and the regrowing showed in profiles.
  std::vector<cv::KeyPoint> corners;
  corners.reserve(image.total() / 16);
  const int m = kEdge - kFastRadius;
  cv::FAST(image(cv::Rect(m, m, image.cols - 2 * m, image.rows - 2 * m)), corners, o.fast_threshold,
           true);
  for (cv::KeyPoint& kp : corners)
    kp.pt += cv::Point2f(m, m);
  FillEmptyCells(image, o.min_fast_threshold, &corners);
  if (o.lowest_fast_threshold < o.min_fast_threshold && static_cast<int>(corners.size()) < target)
    FillEmptyCells(image, o.lowest_fast_threshold, &corners);
  return corners;
}

struct QuadNode {
  float x0, y0, x1, y1;      // [x0, x1) x [y0, y1), level pixels.
  std::vector<int> members;  // Indices of the corners inside, in corner order.
  // More than one corner, and wider or taller than a pixel: corners sit on distinct pixels, so
  // a node at most a pixel wide and tall holds one, and splitting always ends.
  bool CanSplit() const { return members.size() > 1 && (x1 - x0 > 1 || y1 - y0 > 1); }
};

// The non-empty quarters of node, in the order top-left, top-right, bottom-left, bottom-right.
std::vector<QuadNode> Split(const QuadNode& node, const std::vector<cv::KeyPoint>& corners) {
  const float mx = 0.5f * (node.x0 + node.x1), my = 0.5f * (node.y0 + node.y1);
  QuadNode q[4] = {{node.x0, node.y0, mx, my, {}},
                   {mx, node.y0, node.x1, my, {}},
                   {node.x0, my, mx, node.y1, {}},
                   {mx, my, node.x1, node.y1, {}}};
  for (int i : node.members) {
    const cv::Point2f& p = corners[i].pt;
    q[(p.x >= mx ? 1 : 0) + (p.y >= my ? 2 : 0)].members.push_back(i);
  }
  std::vector<QuadNode> children;
  for (QuadNode& child : q)
    if (!child.members.empty()) children.push_back(std::move(child));
  return children;
}

// Roots: about square nodes side by side over the detection area (ORB-SLAM2 uses
// round(width / height) of them; at least one, so tall images work too).
std::vector<QuadNode> RootNodes(const cv::Size& size, const std::vector<cv::KeyPoint>& corners) {
  const float x0 = kEdge, y0 = kEdge, x1 = size.width - kEdge, y1 = size.height - kEdge;
  const int n = std::max(1, static_cast<int>(std::lround((x1 - x0) / (y1 - y0))));
  const float step = (x1 - x0) / n;
  std::vector<QuadNode> roots(n);
  for (int i = 0; i < n; ++i)
    roots[i] = {x0 + i * step, y0, i + 1 == n ? x1 : x0 + (i + 1) * step, y1, {}};
  for (int i = 0; i < static_cast<int>(corners.size()); ++i)
    roots[std::min(n - 1, static_cast<int>((corners[i].pt.x - x0) / step))].members.push_back(i);
  std::vector<QuadNode> non_empty;
  for (QuadNode& root : roots)
    if (!root.members.empty()) non_empty.push_back(std::move(root));
  return non_empty;
}

// One pass of the quadtree: splits every splittable node while that cannot overshoot target,
// else the most populated ones first until there are target nodes (ORB-SLAM2's two phases).
// Returns false when no node can split.
bool SplitPass(const std::vector<cv::KeyPoint>& corners, int target, std::vector<QuadNode>* nodes) {
  std::vector<int> splittable;
  for (int i = 0; i < static_cast<int>(nodes->size()); ++i)
    if ((*nodes)[i].CanSplit()) splittable.push_back(i);
  if (splittable.empty()) return false;
  if (nodes->size() + 3 * splittable.size() >= static_cast<size_t>(target))
    std::stable_sort(splittable.begin(), splittable.end(), [&](int a, int b) {
      return (*nodes)[a].members.size() > (*nodes)[b].members.size();
    });
  std::vector<std::vector<QuadNode>> children(nodes->size());
  size_t count = nodes->size();
  for (int i : splittable) {
    if (count >= static_cast<size_t>(target)) break;
    children[i] = Split((*nodes)[i], corners);
    count += children[i].size() - 1;
  }
  std::vector<QuadNode> next;
  for (size_t i = 0; i < nodes->size(); ++i) {
    if (children[i].empty()) next.push_back(std::move((*nodes)[i]));
    for (QuadNode& child : children[i])
      next.push_back(std::move(child));
  }
  *nodes = std::move(next);
  return true;
}

// At most target corners spread over the level: the strongest of each quadtree node, ordered
// by (y, x).
std::vector<cv::KeyPoint> Distribute(const std::vector<cv::KeyPoint>& corners, const cv::Size& size,
                                     int target) {
  if (corners.empty() || target <= 0) return {};
  std::vector<QuadNode> nodes = RootNodes(size, corners);
  while (nodes.size() < static_cast<size_t>(target) && SplitPass(corners, target, &nodes)) {
  }
  std::vector<cv::KeyPoint> kept;
  for (const QuadNode& node : nodes) {
    int best = node.members.front();
    for (int i : node.members)
      if (corners[i].response > corners[best].response) best = i;
    kept.push_back(corners[best]);
  }
  // The last split may add up to three nodes too many: keep the strongest.
  if (kept.size() > static_cast<size_t>(target)) {
    std::stable_sort(kept.begin(), kept.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
      return a.response > b.response;
    });
    kept.resize(target);
  }
  std::sort(kept.begin(), kept.end(), [](const cv::KeyPoint& a, const cv::KeyPoint& b) {
    return a.pt.y != b.pt.y ? a.pt.y < b.pt.y : a.pt.x < b.pt.x;
  });
  return kept;
}

// Per row v of the orientation disc, its half width: the largest u with u^2 + v^2 <= r (r + 1),
// about the disc of radius r + 1/2 (as ORB's rounded row ends), symmetric under every
// 90-degree rotation so that rotated images give rotated angles.
std::vector<int> DiscHalfWidths() {
  std::vector<int> half(kDiscRadius + 1);
  for (int v = 0; v <= kDiscRadius; ++v) {
    int u = 0;
    while ((u + 1) * (u + 1) + v * v <= kDiscRadius * (kDiscRadius + 1))
      ++u;
    half[v] = u;
  }
  return half;
}

// Direction from (x, y) to the intensity centroid of the disc, degrees in [0, 360), y down.
// Rows y + v and y - v go together: their sum weighs x, their difference y. The moments stay
// below 2^31 (|u|, |v| <= 15, at most 31^2 pixels of at most 255).
float CentroidAngle(const cv::Mat& image, int x, int y, const std::vector<int>& half) {
  const uint8_t* centre = image.ptr<uint8_t>(y) + x;
  const int step = static_cast<int>(image.step);
  int m10 = 0, m01 = 0;
  for (int u = -kDiscRadius; u <= kDiscRadius; ++u)
    m10 += u * centre[u];
  for (int v = 1; v <= kDiscRadius; ++v) {
    const uint8_t* below = centre + v * step;
    const uint8_t* above = centre - v * step;
    int difference = 0;
    for (int u = -half[v]; u <= half[v]; ++u) {
      difference += below[u] - above[u];
      m10 += u * (below[u] + above[u]);
    }
    m01 += v * difference;
  }
  double deg = std::atan2(static_cast<double>(m01), static_cast<double>(m10)) * 180.0 / kPi;
  if (deg < 0) deg += 360.0;
  const float angle = static_cast<float>(deg);
  return angle >= 360.0f ? 0.0f : angle;
}

// The 32 descriptor bytes, byte b in word b / 8 at bit 8 (b % 8).
OrbDescriptor Pack(const uint8_t* bytes) {
  OrbDescriptor d{};
  for (int b = 0; b < 32; ++b)
    d[b / 8] |= static_cast<uint64_t>(bytes[b]) << (8 * (b % 8));
  return d;
}

struct LevelFeatures {
  std::vector<OrbKeypoint> keypoints;
  std::vector<OrbDescriptor> descriptors;
};

// rBRIEF of kps on the (un-blurred) level image. cv::ORB::compute blurs its own padded copy
// (7x7, sigma 2, BORDER_REFLECT_101), uses kp.angle as given and keeps octave-0 keypoints at
// their coordinates; it drops keypoints near the border, none of ours, but class_id keeps the
// pairing exact anyway.
// Level coordinates map to level 0 centre to centre, x0 + 0.5 = (x + 0.5) W0 / W (as
// cv::resize samples, composed over the levels), not x0 = x s^l: that is off by up to 1.3 px at
// level 7 and biases the pose.
void Describe(const cv::Mat& image, int level, cv::Size level0, std::vector<cv::KeyPoint> kps,
              LevelFeatures* out) {
  const double sx = static_cast<double>(level0.width) / image.cols;
  const double sy = static_cast<double>(level0.height) / image.rows;
  for (size_t i = 0; i < kps.size(); ++i) {
    kps[i].class_id = static_cast<int>(i);
    kps[i].octave = 0;
    kps[i].size = kPatchSize;
  }
  const std::vector<cv::KeyPoint> given = kps;
  const cv::Ptr<cv::ORB> orb = cv::ORB::create(static_cast<int>(kps.size()), 1.2f, 1, kEdge, 0, 2,
                                               cv::ORB::FAST_SCORE, kPatchSize, 20);
  cv::Mat descriptors;
  orb->compute(image, kps, descriptors);
  for (int r = 0; r < static_cast<int>(kps.size()); ++r) {
    const cv::KeyPoint& kp = given[kps[r].class_id];
    OrbKeypoint k;
    k.x = static_cast<float>((kp.pt.x + 0.5) * sx - 0.5);
    k.y = static_cast<float>((kp.pt.y + 0.5) * sy - 0.5);
    k.level = level;
    k.angle_deg = kp.angle;
    k.response = kp.response;
    out->keypoints.push_back(k);
    out->descriptors.push_back(Pack(descriptors.ptr<uint8_t>(r)));
  }
}

LevelFeatures ExtractLevel(const cv::Mat& image, int level, cv::Size level0, int target,
                           const OrbOptions& o, const std::vector<int>& half) {
  LevelFeatures out;
  if (image.empty() || target <= 0) return out;
  std::vector<cv::KeyPoint> kps = Distribute(DetectCorners(image, o, target), image.size(), target);
  if (kps.empty()) return out;
  for (cv::KeyPoint& kp : kps)
    kp.angle = CentroidAngle(image, static_cast<int>(kp.pt.x), static_cast<int>(kp.pt.y), half);
  Describe(image, level, level0, std::move(kps), &out);
  return out;
}

void CheckImage(const GreyImage& image) {
  Ensure(image.width >= kMinSide && image.height >= kMinSide,
         "orb: image is " + std::to_string(image.width) + " x " + std::to_string(image.height) +
             " pixels; needs at least " + std::to_string(kMinSide) + " x " +
             std::to_string(kMinSide));
  const size_t expected = static_cast<size_t>(image.width) * image.height;
  Ensure(image.pixels.size() == expected, "orb: image has " + std::to_string(image.pixels.size()) +
                                              " pixels, expected " + std::to_string(image.width) +
                                              " x " + std::to_string(image.height) + " = " +
                                              std::to_string(expected));
}

}  // namespace

void OrbOptions::Check() const {
  Ensure(features >= 50 && features <= 100000, "orb: features must be in [50, 100000]");
  Ensure(levels >= 1 && levels <= 16, "orb: levels must be in [1, 16]");
  Ensure(std::isfinite(scale_factor) && scale_factor > 1 && scale_factor <= 4,
         "orb: scale_factor must be in (1, 4]");
  Ensure(fast_threshold >= 1 && fast_threshold <= 255, "orb: fast_threshold must be in [1, 255]");
  Ensure(min_fast_threshold >= 1 && min_fast_threshold <= fast_threshold,
         "orb: min_fast_threshold must be in [1, fast_threshold]");
  Ensure(lowest_fast_threshold >= 1 && lowest_fast_threshold <= 255,
         "orb: lowest_fast_threshold must be in [1, 255]");
}

OptionTable<OrbOptions> OrbOptions::Table() {
  using O = OrbOptions;
  OptionTable<O> t;
  t.Add("features", &O::features, "ORB keypoints per frame over all pyramid levels",
        {"orb-features"});
  t.Add("levels", &O::levels, "ORB pyramid levels", {"orb-levels"});
  t.Add("scale_factor", &O::scale_factor, "Scale between consecutive ORB pyramid levels",
        {"orb-scale-factor"});
  t.Add("fast_threshold", &O::fast_threshold, "FAST corner threshold, grey levels (0-255)",
        {"orb-fast-threshold"});
  t.Add("min_fast_threshold", &O::min_fast_threshold,
        "FAST threshold in grid cells where fast_threshold finds no corner, grey levels",
        {"orb-min-fast-threshold"});
  t.Add("lowest_fast_threshold", &O::lowest_fast_threshold,
        "FAST threshold in cells still empty after min_fast_threshold (blurred, coded images)",
        {"orb-lowest-fast-threshold"});
  return t;
}

OrbFeatures ExtractOrb(const GreyImage& image, const OrbOptions& options) {
  options.Check();
  CheckImage(image);
  OrbFeatures result;
  for (int l = 0; l < options.levels; ++l)
    result.level_scales.push_back(std::pow(options.scale_factor, l));
  // cv::Mat over the caller's bytes: nothing below writes to level 0.
  const cv::Mat level0(image.height, image.width, CV_8UC1,
                       const_cast<uint8_t*>(image.pixels.data()));
  const std::vector<cv::Mat> pyramid = BuildPyramid(level0, result.level_scales);
  const std::vector<int> targets = FeaturesPerLevel(options);
  const std::vector<int> half = DiscHalfWidths();
  // Each level writes only its own slot, and the slots join in level order: the result does
  // not depend on how OpenCV's pool splits the range.
  std::vector<LevelFeatures> levels(options.levels);
  cv::parallel_for_(cv::Range(0, options.levels), [&](const cv::Range& range) {
    for (int l = range.start; l < range.end; ++l)
      levels[l] = ExtractLevel(pyramid[l], l, level0.size(), targets[l], options, half);
  });
  for (LevelFeatures& level : levels) {
    result.keypoints.insert(result.keypoints.end(), level.keypoints.begin(), level.keypoints.end());
    result.descriptors.insert(result.descriptors.end(), level.descriptors.begin(),
                              level.descriptors.end());
  }
  return result;
}

// The POPCNT instruction where the CPU has it (chosen once at load time): without -mpopcnt,
// __builtin_popcountll is a libgcc call, and matching spends a tenth of its time there.
#if defined(__x86_64__) && defined(__linux__)
__attribute__((target_clones("popcnt", "default")))
#endif
int HammingDistance(const OrbDescriptor& a, const OrbDescriptor& b) {
  int bits = 0;
  for (size_t i = 0; i < a.size(); ++i)
    bits += __builtin_popcountll(a[i] ^ b[i]);
  return bits;
}

}  // namespace codedvo::odometry
