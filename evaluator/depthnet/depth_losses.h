// The depth net's training losses, over the valid pixels V = {p : 0 < d(p) <= max_depth_m} of
// ground truth d and prediction y (CodedVO, Shah et al. 2024, Sec. III-B):
// - L1:   (1 / |V|) sum_V |y - d|.
// - L_dw: the depth-weighted squared error with w = alpha^(-beta d), alpha = 2, beta = 0.3 (the
//   paper's eq. 1 weight), normalised either
//     by the pixel count, (1 / |V|) sum_V w (y - d)^2       (the paper's eq. 1), or
//     by the weights,     sum_V w (y - d)^2 / sum_V w       (the released code's
//                                                            weighted_mse_loss, config.py).
//   The weight follows the ground truth, as in the released code: near pixels count more.
// The released code's weighted sum is the default; a run's config records which one it used.
#pragma once

#include <string>

#include "core/enum_names.h"
#include "core/image.h"
#include "core/option_table.h"

namespace codedvo::depthnet {

enum class LossKind { kL1, kDepthWeighted };
enum class WeightNormalisation { kPixelCount, kWeightSum };

inline constexpr EnumEntry<LossKind> kLossKindNames[] = {{LossKind::kL1, "l1"},
                                                         {LossKind::kDepthWeighted, "dw"}};
inline constexpr EnumEntry<WeightNormalisation> kWeightNormalisationNames[] = {
    {WeightNormalisation::kPixelCount, "pixels"}, {WeightNormalisation::kWeightSum, "weights"}};

struct DepthLossOptions {
  LossKind kind = LossKind::kDepthWeighted;                             // l1 or dw (L_dw).
  WeightNormalisation normalisation = WeightNormalisation::kWeightSum;  // L_dw: weights or pixels.
  double alpha = 2.0;        // L_dw: w = alpha^(-beta d).
  double beta = 0.3;         // L_dw: w = alpha^(-beta d), per metre.
  double max_depth_m = 6.0;  // Ground truth above this (or <= 0) is not a valid pixel.
  // Throws naming the field unless alpha > 1, beta >= 0 and max_depth_m > 0, all finite.
  void Check() const;
  // Every field, one line each: JSON keys (the field names), help and flags.
  static OptionTable<DepthLossOptions> Table();
};

// The loss of prediction against ground truth (one channel each, in metres, the same size), in
// double from the definitions above: the reference the training's libtorch loss is tested
// against. 0 when no pixel is valid. Throws naming the sizes when they differ.
double DepthLoss(const Image& prediction_m, const Image& ground_truth_m,
                 const DepthLossOptions& options);

}  // namespace codedvo::depthnet
