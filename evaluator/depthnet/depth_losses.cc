// The depth losses in double, from their definitions; see depth_losses.h.
#include "evaluator/depthnet/depth_losses.h"

#include <cmath>

#include "core/error.h"

namespace codedvo::depthnet {

void DepthLossOptions::Check() const {
  Ensure(std::isfinite(alpha) && alpha > 1.0,
         "depth loss options: alpha must be above 1, got " + NumberText(alpha));
  Ensure(std::isfinite(beta) && beta >= 0.0,
         "depth loss options: beta must be >= 0 (per metre), got " + NumberText(beta));
  Ensure(
      std::isfinite(max_depth_m) && max_depth_m > 0.0,
      "depth loss options: max_depth_m must be positive (metres), got " + NumberText(max_depth_m));
}

OptionTable<DepthLossOptions> DepthLossOptions::Table() {
  using O = DepthLossOptions;
  OptionTable<O> t;
  t.AddEnum("kind", [](O& o) -> LossKind& { return o.kind; }, kLossKindNames,
            "Loss: l1 (mean absolute error) or dw (depth-weighted squared error, L_dw)", {"loss"});
  t.AddEnum(
      "normalisation", [](O& o) -> WeightNormalisation& { return o.normalisation; },
      kWeightNormalisationNames,
      "L_dw's divisor: weights (sum of w, the released code) or pixels (the paper's 1/N)");
  t.Add("alpha", &O::alpha, "L_dw weight base: w = alpha^(-beta d)");
  t.Add("beta", &O::beta, "L_dw weight rate, per metre: w = alpha^(-beta d)");
  t.Add("max_depth_m", &O::max_depth_m, "Ground truth above this is not a valid pixel, metres");
  return t;
}

double DepthLoss(const Image& prediction_m, const Image& ground_truth_m,
                 const DepthLossOptions& options) {
  options.Check();
  Ensure(prediction_m.channels == 1 && ground_truth_m.channels == 1,
         "depth loss: prediction and ground truth must have one channel each");
  Ensure(prediction_m.width == ground_truth_m.width && prediction_m.height == ground_truth_m.height,
         "depth loss: prediction is " + std::to_string(prediction_m.width) + "x" +
             std::to_string(prediction_m.height) + " but ground truth is " +
             std::to_string(ground_truth_m.width) + "x" + std::to_string(ground_truth_m.height));
  double sum = 0.0, divisor = 0.0;
  for (size_t i = 0; i < ground_truth_m.pixels.size(); ++i) {
    const double d = ground_truth_m.pixels[i];
    if (!(d > 0.0 && d <= options.max_depth_m)) continue;
    const double error = prediction_m.pixels[i] - d;
    if (options.kind == LossKind::kL1) {
      sum += std::fabs(error);
      divisor += 1.0;
      continue;
    }
    const double w = std::pow(options.alpha, -options.beta * d);
    sum += w * error * error;
    divisor += options.normalisation == WeightNormalisation::kWeightSum ? w : 1.0;
  }
  return divisor > 0.0 ? sum / divisor : 0.0;
}

}  // namespace codedvo::depthnet
