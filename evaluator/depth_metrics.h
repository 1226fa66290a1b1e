// Depth-map errors as in the CodedVO paper (Shah et al., RA-L 2024, Tables I and II), with the
// standard definitions of Eigen et al. (NIPS 2014) over the valid pixels V of one frame:
//   delta_k = |{max(g/p, p/g) < 1.25^k}| / |V|,   AbsRel = mean(|g - p| / g),
//   SqRel = mean((g - p)^2 / g),   RMSE = sqrt(mean((g - p)^2)),
//   RMSElog = sqrt(mean((ln g - ln p)^2)),   l1 = mean(|g - p|),
//   l1_lt3 = mean(|g - p|) over the valid pixels with g < 3 m.
// A pixel is valid when g is finite with 0 < g <= max_depth and p is finite with p > 0.
// A sequence is scored per frame, then the per-frame figures are averaged (the convention of
// the paper and of Eigen et al.); pixel-pooled figures are available too (DepthSums).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/image.h"
#include "core/option_table.h"

namespace codedvo {

struct DepthMetricOptions {
  double max_depth_m = 6.0;   // Ground truth beyond this is ignored (CodedVO: 6 m).
  double near_limit_m = 3.0;  // l1_lt3 uses ground truth below this.
  // Throws naming the option if a limit is not positive and finite.
  void Check() const;
  // Both fields, one line each: JSON keys (the field names), help and flags
  // (core/option_table.h).
  static OptionTable<DepthMetricOptions> Table();
};

// Sums over valid pixels, from which every metric follows. Adding sums pools pixels.
struct DepthSums {
  int64_t valid = 0;
  int64_t delta_hits[3] = {0, 0, 0};
  double abs_rel = 0, sq_rel = 0, sq_err = 0, sq_log = 0, abs_err = 0;
  int64_t near_valid = 0;
  double near_abs_err = 0;

  void Add(const DepthSums& other);
};

struct DepthMetrics {
  int64_t valid_pixels = 0;                   // |V|.
  int64_t near_pixels = 0;                    // Valid pixels with g < near_limit_m.
  double delta1 = 0, delta2 = 0, delta3 = 0;  // Fractions in [0, 1].
  double abs_rel = 0, sq_rel = 0;             // AbsRel (1), SqRel (m).
  double rmse = 0, rmse_log = 0;              // m, log-metres.
  double l1 = 0;                              // m.
  double l1_lt3 = 0;  // m; NaN when no valid pixel is nearer than near_limit_m.
};

// Whether a (ground truth, prediction) pair is a valid pixel: the rule above.
inline bool IsValidDepthPair(double g, double p, const DepthMetricOptions& options) {
  return std::isfinite(g) && g > 0 && g <= options.max_depth_m && std::isfinite(p) && p > 0;
}

// Sums over one frame. gt and pred must have one channel and the same size; context names the
// pair in the size-mismatch error.
DepthSums AccumulateDepth(const Image& gt_m, const Image& pred_m, const DepthMetricOptions& options,
                          const std::string& context);

// Metrics from sums (NaN everywhere if there are no valid pixels).
DepthMetrics MetricsFromSums(const DepthSums& sums);

// Mean of per-frame metrics over frames with valid pixels; l1_lt3 over frames where it is
// defined. Pixel counts are summed.
DepthMetrics MeanOverFrames(const std::vector<DepthMetrics>& frames);

// {"delta1", "delta2", "delta3", "abs_rel", "sq_rel", "rmse", "rmse_log", "l1", "l1_lt3",
//  "valid_pixels"}; NaN is written as null.
nlohmann::json DepthMetricsJson(const DepthMetrics& metrics);

// The metric names in the order of the paper's tables.
std::vector<std::string> DepthMetricNames();

}  // namespace codedvo
