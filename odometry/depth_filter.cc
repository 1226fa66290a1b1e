// Median-based depth outlier rejection; see depth_filter.h.
#include "odometry/depth_filter.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"

namespace codedvo::odometry {

// Neighbours agreeing with a pixel that make it an inlier whatever the median says: a pixel on
// the narrow side of a depth edge has the wrong median but 8 or more agreeing neighbours in a
// 5 x 5 window (even with 20 % outliers), a random outlier almost never 4.
constexpr int kMinSupport = 4;

Image RejectDepthOutliers(const Image& depth_m, double max_relative_deviation, int radius) {
  Ensure(depth_m.channels == 1, "depth filter: expected a 1-channel depth map");
  Ensure(radius >= 1 && radius <= 10, "depth filter: radius must be in [1, 10]");
  Ensure(std::isfinite(max_relative_deviation) && max_relative_deviation > 0,
         "depth filter: max_relative_deviation must be positive");
  Image out = depth_m;
  std::vector<float> window;
  window.reserve((2 * radius + 1) * (2 * radius + 1));
  for (int y = 0; y < depth_m.height; ++y)
    for (int x = 0; x < depth_m.width; ++x) {
      const float z = depth_m.At(x, y);
      if (!(z > 0.0f)) continue;
      window.clear();
      int support = 0;  // Neighbours within the tolerance of z.
      for (int dy = -radius; dy <= radius; ++dy)
        for (int dx = -radius; dx <= radius; ++dx) {
          const int xs = x + dx, ys = y + dy;
          if (xs < 0 || ys < 0 || xs >= depth_m.width || ys >= depth_m.height) continue;
          const float v = depth_m.At(xs, ys);
          if (!(v > 0.0f)) continue;
          window.push_back(v);
          support += (dx || dy) && std::fabs(v - z) <= max_relative_deviation * z;
        }
      if (support >= kMinSupport) continue;
      auto mid = window.begin() + window.size() / 2;
      std::nth_element(window.begin(), mid, window.end());
      if (std::fabs(z - *mid) > max_relative_deviation * *mid) out.At(x, y) = *mid;
    }
  return out;
}

}  // namespace codedvo::odometry
