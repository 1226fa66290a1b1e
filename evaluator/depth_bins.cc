// Depth errors by ground-truth depth range; see depth_bins.h.
#include "evaluator/depth_bins.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace codedvo {

void CheckDepthBinEdges(const std::vector<double>& edges_m, const std::string& what) {
  Ensure(edges_m.size() >= 2, what + ": depth bins need at least two edges (metres)");
  for (size_t i = 0; i < edges_m.size(); ++i) {
    Ensure(std::isfinite(edges_m[i]) && edges_m[i] >= 0,
           what + ": depth bin edge " + NumberText(edges_m[i]) + " is not a depth in metres");
    Ensure(i == 0 || edges_m[i] > edges_m[i - 1],
           what + ": depth bin edges must be strictly increasing");
  }
}

DepthBinSums::DepthBinSums(std::vector<double> edges) : edges_m(std::move(edges)) {
  CheckDepthBinEdges(edges_m, "depth bins");
  const size_t n = edges_m.size() - 1;
  pixels.assign(n, 0);
  delta1_hits.assign(n, 0);
  abs_err.assign(n, 0.0);
  gt_sum.assign(n, 0.0);
  pred_sum.assign(n, 0.0);
}

void DepthBinSums::Add(const DepthBinSums& o) {
  Ensure(o.edges_m == edges_m, "depth bins: cannot add sums over other edges");
  for (int b = 0; b < BinCount(); ++b) {
    pixels[b] += o.pixels[b];
    delta1_hits[b] += o.delta1_hits[b];
    abs_err[b] += o.abs_err[b];
    gt_sum[b] += o.gt_sum[b];
    pred_sum[b] += o.pred_sum[b];
  }
}

void AccumulateDepthBins(const Image& gt_m, const Image& pred_m, const DepthMetricOptions& options,
                         const std::string& context, DepthBinSums* sums) {
  Ensure(gt_m.channels == 1 && pred_m.channels == 1 && gt_m.SameSize(pred_m),
         context + ": depth bins need one-channel depth maps of one size");
  const std::vector<double>& e = sums->edges_m;
  for (size_t i = 0; i < gt_m.pixels.size(); ++i) {
    const double g = gt_m.pixels[i];
    const double p = pred_m.pixels[i];
    if (!IsValidDepthPair(g, p, options) || g < e.front() || g > e.back()) continue;
    const int after = static_cast<int>(std::upper_bound(e.begin(), e.end(), g) - e.begin());
    const int b = std::min(after - 1, sums->BinCount() - 1);  // g = e_n: the last bin.
    ++sums->pixels[b];
    sums->delta1_hits[b] += std::max(g / p, p / g) < 1.25;
    sums->abs_err[b] += std::fabs(g - p);
    sums->gt_sum[b] += g;
    sums->pred_sum[b] += p;
  }
}

nlohmann::json DepthBinsJson(const DepthBinSums& s) {
  int64_t total = 0;
  for (int64_t n : s.pixels)
    total += n;
  auto ratio = [](double a, int64_t n) -> nlohmann::json {
    if (n == 0) return nullptr;
    return a / static_cast<double>(n);
  };
  nlohmann::json bins = nlohmann::json::array();
  for (int b = 0; b < s.BinCount(); ++b) {
    bins.push_back({{"from_m", s.edges_m[b]},
                    {"to_m", s.edges_m[b + 1]},
                    {"pixels", s.pixels[b]},
                    {"share", ratio(static_cast<double>(s.pixels[b]), total)},
                    {"delta1", ratio(static_cast<double>(s.delta1_hits[b]), s.pixels[b])},
                    {"l1", ratio(s.abs_err[b], s.pixels[b])},
                    {"mean_gt_m", ratio(s.gt_sum[b], s.pixels[b])},
                    {"mean_pred_m", ratio(s.pred_sum[b], s.pixels[b])}});
  }
  return bins;
}

}  // namespace codedvo
