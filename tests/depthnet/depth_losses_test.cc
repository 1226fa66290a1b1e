// The depth net's options, parameter count and reference losses (evaluator/depthnet/unet.h,
// depth_losses.h), against hand-computed values; no libtorch needed.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "evaluator/depthnet/depth_losses.h"
#include "evaluator/depthnet/unet.h"
#include "tests/test_util.h"

namespace codedvo::depthnet {
namespace {

using testing::ErrorOf;

TEST(UNet, ParameterCountIsTheReleasedCodes) {
  // count_parameters(U_Net()) of ../shared/peers/codedvo/unet.py.
  EXPECT_EQ(UNetParameterCount({}), 34527041);
  // A quarter of the width: the 3x3 convs' weights a sixteenth, the rest (the first conv's
  // input side, biases, BatchNorm, head) a quarter; libtorch's own count agrees
  // (torch_unet_test.cc).
  UNetOptions compact;
  compact.width = 16;
  EXPECT_EQ(UNetParameterCount(compact), 2162129);
}

TEST(UNet, OptionsNameTheField) {
  UNetOptions bad;
  bad.width = 0;
  EXPECT_NE(ErrorOf([&] { bad.Check(); }).find("width must be in [1, 256], got 0"),
            std::string::npos);
  bad = {};
  bad.input_channels = 9;
  EXPECT_NE(ErrorOf([&] { bad.Check(); }).find("input_channels"), std::string::npos);
}

TEST(UNet, SizesPadUpToMultiplesOfSixteen) {
  EXPECT_EQ(UNetPaddedSize(480), 480);
  EXPECT_EQ(UNetPaddedSize(481), 496);
  EXPECT_EQ(UNetPaddedSize(1), 16);
}

// Ground truth 1, 2, 4 m and two invalid pixels (0 and beyond 6 m); prediction off by
// +0.5, -1, +2 m on the valid ones.
void Pair(Image* prediction, Image* truth) {
  *truth = Image(5, 1, 1);
  *prediction = Image(5, 1, 1);
  const float d[5] = {1.0f, 2.0f, 4.0f, 0.0f, 7.0f};
  const float y[5] = {1.5f, 1.0f, 6.0f, 3.0f, 1.0f};
  for (int i = 0; i < 5; ++i) {
    truth->pixels[i] = d[i];
    prediction->pixels[i] = y[i];
  }
}

TEST(DepthLoss, L1IsTheMeanAbsoluteErrorOverValidPixels) {
  Image y, d;
  Pair(&y, &d);
  DepthLossOptions options;
  options.kind = LossKind::kL1;
  EXPECT_DOUBLE_EQ(DepthLoss(y, d, options), (0.5 + 1.0 + 2.0) / 3.0);
}

TEST(DepthLoss, DepthWeightedByWeightSumAndByPixelCount) {
  Image y, d;
  Pair(&y, &d);
  const double w1 = std::pow(2.0, -0.3), w2 = std::pow(2.0, -0.6), w4 = std::pow(2.0, -1.2);
  const double sum = w1 * 0.25 + w2 * 1.0 + w4 * 4.0;
  DepthLossOptions options;  // dw, normalised by the weights (the released code's).
  EXPECT_NEAR(DepthLoss(y, d, options), sum / (w1 + w2 + w4), 1e-12);
  options.normalisation = WeightNormalisation::kPixelCount;  // The paper's 1/N.
  EXPECT_NEAR(DepthLoss(y, d, options), sum / 3.0, 1e-12);
  // Near pixels weigh more: the same 1 m error costs 2^0.9 = 1.87 times as much at 1 m as at
  // 4 m.
  const Image near_truth(1, 1, 1, 1.0f), far_truth(1, 1, 1, 4.0f);
  const double near = DepthLoss(Image(1, 1, 1, 2.0f), near_truth, options);
  const double far = DepthLoss(Image(1, 1, 1, 5.0f), far_truth, options);
  EXPECT_NEAR(near / far, 1.866, 1e-3);
}

TEST(DepthLoss, NoValidPixelGivesZeroAndMismatchedSizesAnError) {
  Image y(3, 2, 1, 1.0f), d(3, 2, 1, 0.0f);
  EXPECT_EQ(DepthLoss(y, d, {}), 0.0);
  const Image small(2, 2, 1, 1.0f);
  EXPECT_NE(
      ErrorOf([&] { DepthLoss(small, d, {}); }).find("prediction is 2x2 but ground truth is 3x2"),
      std::string::npos);
  DepthLossOptions bad;
  bad.alpha = 1.0;
  EXPECT_NE(ErrorOf([&] { DepthLoss(y, d, bad); }).find("alpha must be above 1"),
            std::string::npos);
}

}  // namespace
}  // namespace codedvo::depthnet
