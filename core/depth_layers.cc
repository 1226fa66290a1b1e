#include "core/depth_layers.h"

#include <cmath>
#include <string>

#include "core/error.h"
#include "core/limits.h"

namespace codedvo {

std::vector<double> LinspaceDepthsM(double min_m, double max_m, int count) {
  Ensure(count >= 1 && count <= kMaxDepthLayers, "depth samples: count must be in [1, " +
                                                     std::to_string(kMaxDepthLayers) + "], got " +
                                                     std::to_string(count));
  Ensure(std::isfinite(min_m) && std::isfinite(max_m) && min_m > 0 && max_m >= min_m,
         "depth samples: need 0 < min <= max, got " + std::to_string(min_m) + " and " +
             std::to_string(max_m));
  Ensure(count == 1 || max_m > min_m, "depth samples: min equals max with more than one sample");
  std::vector<double> depths(static_cast<size_t>(count));
  const double step = count == 1 ? 0.0 : (max_m - min_m) / (count - 1);
  for (int i = 0; i < count; ++i)
    depths[i] = i * step + min_m;
  if (count > 1) depths.back() = max_m;
  return depths;
}

void CheckDepthSamples(const std::vector<double>& depths_m, const std::string& name) {
  Ensure(!depths_m.empty(), name + ": no depth samples");
  Ensure(depths_m.size() <= static_cast<size_t>(kMaxDepthLayers),
         name + ": " + std::to_string(depths_m.size()) + " depth samples, above the limit of " +
             std::to_string(kMaxDepthLayers));
  for (size_t i = 0; i < depths_m.size(); ++i) {
    const std::string entry = name + "[" + std::to_string(i) + "]";
    Ensure(
        std::isfinite(depths_m[i]) && depths_m[i] > 0,
        entry + " is " + std::to_string(depths_m[i]) + ", not a positive finite number of metres");
    Ensure(i == 0 || depths_m[i] > depths_m[i - 1], name +
                                                        " must be strictly increasing: " + entry +
                                                        " does not increase on the entry "
                                                        "before it");
  }
}

namespace {

// The midpoint of the inverse depths of samples j and j + 1.
double Boundary(const std::vector<double>& depths_m, size_t j) {
  return 0.5 * (1.0 / depths_m[j] + 1.0 / depths_m[j + 1]);
}

// Inverse depth decreases with the index: binary search for the first boundary at or below w.
template <typename BoundaryAt>
int FirstBoundaryAtOrBelow(double w, int last, const BoundaryAt& boundary) {
  int lo = 0;
  int hi = last;
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (w >= boundary(mid)) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return lo;
}

}  // namespace

int NearestLayerInInverseDepth(double depth_m, const std::vector<double>& depths_m) {
  return FirstBoundaryAtOrBelow(1.0 / depth_m, static_cast<int>(depths_m.size()) - 1,
                                [&](int j) { return Boundary(depths_m, j); });
}

InverseDepthLayers::InverseDepthLayers(const std::vector<double>& depths_m) {
  for (size_t j = 0; j + 1 < depths_m.size(); ++j)
    boundaries_.push_back(Boundary(depths_m, j));
}

int InverseDepthLayers::Nearest(double depth_m) const {
  const double w = 1.0 / depth_m;
  const int count = static_cast<int>(boundaries_.size());
  if (count > kCountedBoundaries)
    return FirstBoundaryAtOrBelow(w, count, [&](int j) { return boundaries_[j]; });
  // The boundaries decrease, so the first one at or below w is preceded by exactly those above
  // it: counting them takes no branch (a binary search mispredicts on every level for noisy
  // depth).
  int above = 0;
  for (int j = 0; j < count; ++j)
    above += boundaries_[j] > w;
  return above;
}

}  // namespace codedvo
