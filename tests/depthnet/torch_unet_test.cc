// The libtorch U-Net and losses (evaluator/depthnet/torch_unet.h): the released code's
// parameter count and names, output shapes, padding for other sizes, seeded reproducibility,
// and the tensor losses equal to the reference losses of depth_losses.h.
#include "evaluator/depthnet/torch_unet.h"

#include <gtest/gtest.h>

#include <random>

namespace codedvo::depthnet {
namespace {

UNetOptions Width(int width) {
  UNetOptions options;
  options.width = width;
  return options;
}

TEST(TorchUNet, ParameterCountsMatchTheFormulaAndTheReleasedCode) {
  for (const int width : {4, 16, 64}) {
    SCOPED_TRACE(width);
    const UNet net(Width(width));
    EXPECT_EQ(TrainableParameterCount(*net), UNetParameterCount(Width(width)));
  }
  EXPECT_EQ(TrainableParameterCount(*UNet(UNetOptions{})), 34527041);
}

TEST(TorchUNet, TheLayersAreTheReleasedCodesAtWidth64) {
  const UNet net(UNetOptions{});
  int convs = 0, norms = 0, ups = 0, pools = 0;
  std::vector<int64_t> encoder_out;
  for (const auto& item : net->named_modules()) {
    if (auto* conv = item.value()->as<torch::nn::Conv2d>()) {
      ++convs;
      if (item.key().rfind("Conv", 0) == 0 && item.key().find(".conv.3") != std::string::npos)
        encoder_out.push_back(conv->options.out_channels());
    }
    norms += item.value()->as<torch::nn::BatchNorm2d>() != nullptr;
    ups += item.value()->as<torch::nn::Upsample>() != nullptr;
    pools += item.value()->as<torch::nn::MaxPool2d>() != nullptr;
  }
  // 5 encoder blocks x 2 + 4 up-convs + 4 decoder blocks x 2 + the 1x1 head; a BatchNorm after
  // every 3x3 conv; one shared max-pool; one upsampling per decoder step.
  EXPECT_EQ(convs, 23);
  EXPECT_EQ(norms, 22);
  EXPECT_EQ(ups, 4);
  EXPECT_EQ(pools, 1);
  EXPECT_EQ(encoder_out, (std::vector<int64_t>{64, 128, 256, 512, 1024}));
  EXPECT_EQ(TrainableParameterCount(*net), 34527041);
}

TEST(TorchUNet, ParameterNamesAreTheReleasedCodes) {
  const UNet net(Width(4));
  const auto names = net->named_parameters().keys();
  for (const char* name : {"Conv1.conv.0.weight", "Conv1.conv.1.weight", "Conv5.conv.4.bias",
                           "Up5.up.1.weight", "Up_conv2.conv.3.weight", "Conv_1x1.bias"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
}

TEST(TorchUNet, OutputIsOneChannelAtTheInputSizeEvenWhenPadded) {
  torch::manual_seed(3);
  UNet net(Width(4));
  net->eval();
  const torch::Tensor x = torch::rand({2, 3, 32, 48});
  EXPECT_EQ(net->forward(x).sizes(), (std::vector<int64_t>{2, 1, 32, 48}));
  // 30 x 45 is padded to 32 x 48 by replication and cropped back.
  const torch::Tensor odd = x.slice(2, 0, 30).slice(3, 0, 45);
  const torch::Tensor out = ForwardPadded(net, odd);
  EXPECT_EQ(out.sizes(), (std::vector<int64_t>{2, 1, 30, 45}));
  const torch::Tensor padded = torch::nn::functional::pad(
      odd, torch::nn::functional::PadFuncOptions({0, 3, 0, 2}).mode(torch::kReplicate));
  EXPECT_TRUE(torch::equal(out, net->forward(padded).slice(2, 0, 30).slice(3, 0, 45)));
}

TEST(TorchUNet, TheSameSeedGivesTheSameNetAndOutput) {
  const torch::Tensor x = torch::rand({1, 3, 16, 16});
  torch::manual_seed(11);
  UNet a(Width(4));
  torch::manual_seed(11);
  UNet b(Width(4));
  a->eval();
  b->eval();
  EXPECT_TRUE(torch::equal(a->forward(x), b->forward(x)));
  // init_weights: conv weights ~ N(0, 0.02), BatchNorm scales ~ N(1, 0.02).
  const torch::Tensor w = a->named_parameters()["Conv3.conv.3.weight"];
  EXPECT_NEAR(w.std().item<double>(), 0.02, 0.002);
  EXPECT_NEAR(a->named_parameters()["Conv3.conv.1.weight"].mean().item<double>(), 1.0, 0.01);
}

Image ToImage(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat);
  Image image(static_cast<int>(c.size(1)), static_cast<int>(c.size(0)), 1);
  std::copy(c.data_ptr<float>(), c.data_ptr<float>() + c.numel(), image.pixels.begin());
  return image;
}

TEST(TorchUNet, TensorLossesEqualTheReferenceLosses) {
  torch::manual_seed(5);
  // Ground truth over 0..8 m (some beyond 6 m, some 0), prediction near it.
  torch::Tensor truth = torch::rand({12, 17}) * 8.0;
  truth.index_put_({truth < 0.5}, 0.0);
  const torch::Tensor prediction = truth + torch::randn({12, 17}) * 0.7;
  for (const LossKind kind : {LossKind::kL1, LossKind::kDepthWeighted})
    for (const WeightNormalisation n :
         {WeightNormalisation::kWeightSum, WeightNormalisation::kPixelCount}) {
      DepthLossOptions options;
      options.kind = kind;
      options.normalisation = n;
      const double reference = DepthLoss(ToImage(prediction), ToImage(truth), options);
      const torch::Tensor loss = DepthLossTensor(prediction.reshape({1, 1, 12, 17}),
                                                 truth.reshape({1, 1, 12, 17}), options);
      EXPECT_NEAR(loss.item<double>(), reference, 1e-5 * reference);
      EXPECT_GT(reference, 0.1);
    }
}

TEST(TorchUNet, LossGradientReachesOnlyValidPixels) {
  torch::Tensor prediction = torch::full({1, 1, 1, 3}, 2.0, torch::requires_grad());
  const torch::Tensor truth = torch::tensor({1.0f, 0.0f, 7.0f}).reshape({1, 1, 1, 3});
  DepthLossTensor(prediction, truth, {}).backward();
  const torch::Tensor grad = prediction.grad().flatten();
  // Only pixel 0 is valid: the loss is (2 - 1)^2 w / w, its gradient 2 (2 - 1).
  EXPECT_NEAR(grad[0].item<double>(), 2.0, 1e-6);
  EXPECT_EQ(grad[1].item<double>(), 0.0);
  EXPECT_EQ(grad[2].item<double>(), 0.0);
}

}  // namespace
}  // namespace codedvo::depthnet
