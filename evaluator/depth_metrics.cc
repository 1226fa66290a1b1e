#include "evaluator/depth_metrics.h"

#include <cmath>
#include <limits>

#include "core/error.h"

namespace codedvo {

void DepthMetricOptions::Check() const {
  Ensure(std::isfinite(max_depth_m) && max_depth_m > 0,
         "depth metrics options: max_depth_m must be positive (metres), got " +
             NumberText(max_depth_m));
  Ensure(std::isfinite(near_limit_m) && near_limit_m > 0,
         "depth metrics options: near_limit_m must be positive (metres), got " +
             NumberText(near_limit_m));
}

OptionTable<DepthMetricOptions> DepthMetricOptions::Table() {
  using O = DepthMetricOptions;
  OptionTable<O> t;
  t.Add("max_depth_m", &O::max_depth_m, "Largest valid ground truth, metres", {"max-depth"});
  t.Add("near_limit_m", &O::near_limit_m, "l1_lt3 scores ground truth below this, metres");
  return t;
}

void DepthSums::Add(const DepthSums& o) {
  valid += o.valid;
  for (int k = 0; k < 3; ++k)
    delta_hits[k] += o.delta_hits[k];
  abs_rel += o.abs_rel;
  sq_rel += o.sq_rel;
  sq_err += o.sq_err;
  sq_log += o.sq_log;
  abs_err += o.abs_err;
  near_valid += o.near_valid;
  near_abs_err += o.near_abs_err;
}

DepthSums AccumulateDepth(const Image& gt_m, const Image& pred_m, const DepthMetricOptions& options,
                          const std::string& context) {
  options.Check();
  if (gt_m.channels != 1 || pred_m.channels != 1) {
    throw Error(context + ": depth maps must have one channel");
  }
  if (!gt_m.SameSize(pred_m)) {
    throw Error(context + ": size mismatch, ground truth is " + std::to_string(gt_m.width) + "x" +
                std::to_string(gt_m.height) + " but prediction is " + std::to_string(pred_m.width) +
                "x" + std::to_string(pred_m.height));
  }
  const double thresholds[3] = {1.25, 1.25 * 1.25, 1.25 * 1.25 * 1.25};
  DepthSums s;
  for (size_t i = 0; i < gt_m.pixels.size(); ++i) {
    const double g = gt_m.pixels[i];
    const double p = pred_m.pixels[i];
    if (!IsValidDepthPair(g, p, options)) continue;
    ++s.valid;
    const double ratio = std::max(g / p, p / g);
    for (int k = 0; k < 3; ++k)
      s.delta_hits[k] += ratio < thresholds[k];
    const double diff = g - p;
    const double log_diff = std::log(g) - std::log(p);
    s.abs_rel += std::fabs(diff) / g;
    s.sq_rel += diff * diff / g;
    s.sq_err += diff * diff;
    s.sq_log += log_diff * log_diff;
    s.abs_err += std::fabs(diff);
    if (g < options.near_limit_m) {
      ++s.near_valid;
      s.near_abs_err += std::fabs(diff);
    }
  }
  return s;
}

DepthMetrics MetricsFromSums(const DepthSums& s) {
  DepthMetrics m;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m.valid_pixels = s.valid;
  m.near_pixels = s.near_valid;
  const double n = static_cast<double>(s.valid);
  if (s.valid == 0) {
    m.delta1 = m.delta2 = m.delta3 = m.abs_rel = m.sq_rel = m.rmse = m.rmse_log = m.l1 = nan;
    m.l1_lt3 = nan;
    return m;
  }
  m.delta1 = s.delta_hits[0] / n;
  m.delta2 = s.delta_hits[1] / n;
  m.delta3 = s.delta_hits[2] / n;
  m.abs_rel = s.abs_rel / n;
  m.sq_rel = s.sq_rel / n;
  m.rmse = std::sqrt(s.sq_err / n);
  m.rmse_log = std::sqrt(s.sq_log / n);
  m.l1 = s.abs_err / n;
  m.l1_lt3 = s.near_valid ? s.near_abs_err / static_cast<double>(s.near_valid) : nan;
  return m;
}

DepthMetrics MeanOverFrames(const std::vector<DepthMetrics>& frames) {
  DepthMetrics mean;
  int counted = 0, near_counted = 0;
  double* const fields[] = {&mean.delta1, &mean.delta2, &mean.delta3,   &mean.abs_rel,
                            &mean.sq_rel, &mean.rmse,   &mean.rmse_log, &mean.l1};
  for (const DepthMetrics& f : frames) {
    mean.valid_pixels += f.valid_pixels;
    mean.near_pixels += f.near_pixels;
    if (f.valid_pixels == 0) continue;
    const double values[] = {f.delta1, f.delta2, f.delta3,   f.abs_rel,
                             f.sq_rel, f.rmse,   f.rmse_log, f.l1};
    for (int k = 0; k < 8; ++k)
      *fields[k] += values[k];
    ++counted;
    if (f.near_pixels > 0) {
      mean.l1_lt3 += f.l1_lt3;
      ++near_counted;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double* field : fields)
    *field = counted ? *field / counted : nan;
  mean.l1_lt3 = near_counted ? mean.l1_lt3 / near_counted : nan;
  return mean;
}

namespace {
nlohmann::json Number(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json DepthMetricsJson(const DepthMetrics& m) {
  return {{"delta1", Number(m.delta1)},     {"delta2", Number(m.delta2)},
          {"delta3", Number(m.delta3)},     {"abs_rel", Number(m.abs_rel)},
          {"sq_rel", Number(m.sq_rel)},     {"rmse", Number(m.rmse)},
          {"rmse_log", Number(m.rmse_log)}, {"l1", Number(m.l1)},
          {"l1_lt3", Number(m.l1_lt3)},     {"valid_pixels", m.valid_pixels}};
}

std::vector<std::string> DepthMetricNames() {
  return {"delta1", "delta2", "delta3", "abs_rel", "sq_rel", "rmse", "rmse_log", "l1", "l1_lt3"};
}

}  // namespace codedvo
