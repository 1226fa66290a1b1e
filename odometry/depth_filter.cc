// Median-based depth outlier rejection; see depth_filter.h.
#include "odometry/depth_filter.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace codedvo::odometry {
namespace {

// Neighbours agreeing with a pixel that make it an inlier whatever the median says: a pixel on
// the narrow side of a depth edge has the wrong median but 8 or more agreeing neighbours in a
// 5 x 5 window (even with 20 % outliers), a random outlier almost never 4.
constexpr int kMinSupport = 4;

void CheckArguments(const Image& depth_m, double max_relative_deviation, int radius) {
  Ensure(depth_m.channels == 1, "depth filter: expected a 1-channel depth map");
  Ensure(radius >= 1 && radius <= 10, "depth filter: radius must be in [1, 10]");
  Ensure(std::isfinite(max_relative_deviation) && max_relative_deviation > 0,
         "depth filter: max_relative_deviation must be positive");
}

// The repaired depth at (x, y). The support is counted ring by ring from the centre and the
// count stops at kMinSupport: on a smooth surface the first ring decides, and the median is
// only needed where the pixel lacks support (the decision is the same as counting them all).
float Repaired(const Image& depth_m, int x, int y, float deviation, int radius) {
  const float z = depth_m.At(x, y);
  if (!(z > 0.0f)) return z;
  const float tolerance = deviation * z;
  int support = 0;
  for (int ring = 1; ring <= radius; ++ring)
    for (int dy = -ring; dy <= ring; ++dy) {
      const int ys = y + dy;
      if (ys < 0 || ys >= depth_m.height) continue;
      const int step = (dy == -ring || dy == ring) ? 1 : 2 * ring;  // Only the ring's border.
      for (int dx = -ring; dx <= ring; dx += step) {
        const int xs = x + dx;
        if (xs < 0 || xs >= depth_m.width) continue;
        const float v = depth_m.At(xs, ys);
        if (v > 0.0f && std::fabs(v - z) <= tolerance && ++support >= kMinSupport) return z;
      }
    }
  std::vector<float> window;
  for (int ys = std::max(0, y - radius); ys <= std::min(depth_m.height - 1, y + radius); ++ys)
    for (int xs = std::max(0, x - radius); xs <= std::min(depth_m.width - 1, x + radius); ++xs) {
      const float v = depth_m.At(xs, ys);
      if (v > 0.0f) window.push_back(v);
    }
  auto mid = window.begin() + window.size() / 2;
  std::nth_element(window.begin(), mid, window.end());
  return std::fabs(z - *mid) > deviation * *mid ? *mid : z;
}

}  // namespace

float RepairedDepthAt(const Image& depth_m, int x, int y, double max_relative_deviation,
                      int radius) {
  CheckArguments(depth_m, max_relative_deviation, radius);
  Ensure(x >= 0 && y >= 0 && x < depth_m.width && y < depth_m.height,
         "depth filter: pixel outside the depth map");
  return Repaired(depth_m, x, y, static_cast<float>(max_relative_deviation), radius);
}

Image RejectDepthOutliers(const Image& depth_m, double max_relative_deviation, int radius) {
  CheckArguments(depth_m, max_relative_deviation, radius);
  Image out = depth_m;
  const float deviation = static_cast<float>(max_relative_deviation);
  for (int y = 0; y < depth_m.height; ++y)
    for (int x = 0; x < depth_m.width; ++x)
      out.At(x, y) = Repaired(depth_m, x, y, deviation, radius);
  return out;
}

}  // namespace codedvo::odometry
