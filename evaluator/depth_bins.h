// Depth errors by ground-truth depth range: which depths a net gets right, and whether its
// predictions follow the ground truth at all. A single mean hides the difference between a net
// that reads depth and one that predicts its training room's typical depth everywhere: the
// latter scores delta1 only in the bins around that depth, and its mean prediction is about the
// same in every bin.
// For edges e_0 < e_1 < ... < e_n (metres), bin b holds the valid pixels (depth_metrics.h) with
// e_b <= g < e_{b+1} (the last bin also g = e_n); per bin, pooled over every frame's pixels:
//   share = pixels_b / (pixels in any bin),   delta1_b = |{max(g/p, p/g) < 1.25}| / pixels_b,
//   l1_b = mean |g - p|,   mean_gt_b = mean g,   mean_pred_b = mean p.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/image.h"
#include "evaluator/depth_metrics.h"

namespace codedvo {

// The edges `codedvo eval depth` and the bench's score stage use unless told otherwise: the
// layers where the CodedVO bank's PSFs change fastest are the nearest ones.
inline const std::vector<double> kDefaultDepthBinEdgesM = {0.0, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0};

// Throws codedvo::Error naming `what` unless edges has at least two finite, non-negative,
// strictly increasing values.
void CheckDepthBinEdges(const std::vector<double>& edges_m, const std::string& what);

// Sums per bin, from which every figure above follows; adding sums pools pixels.
struct DepthBinSums {
  std::vector<double> edges_m;       // n + 1 edges.
  std::vector<int64_t> pixels;       // n bins: valid pixels in the bin.
  std::vector<int64_t> delta1_hits;  // Of those, max(g/p, p/g) < 1.25.
  std::vector<double> abs_err;       // Sum of |g - p|.
  std::vector<double> gt_sum;        // Sum of g.
  std::vector<double> pred_sum;      // Sum of p.

  // No bins (no edges).
  DepthBinSums() = default;
  // Empty sums over edges_m (checked).
  explicit DepthBinSums(std::vector<double> edges_m);
  int BinCount() const { return static_cast<int>(pixels.size()); }
  // Adds other's sums; throws unless its edges are the same.
  void Add(const DepthBinSums& other);
};

// Adds one frame's valid pixels to sums. gt and pred must have one channel and the same size;
// context names the pair in errors.
void AccumulateDepthBins(const Image& gt_m, const Image& pred_m, const DepthMetricOptions& options,
                         const std::string& context, DepthBinSums* sums);

// One object per bin, near to far: {"from_m", "to_m", "pixels", "share", "delta1", "l1",
// "mean_gt_m", "mean_pred_m"}; an empty bin's figures are null.
nlohmann::json DepthBinsJson(const DepthBinSums& sums);

}  // namespace codedvo
