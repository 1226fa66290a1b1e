// The U-Net and the losses in libtorch; see torch_unet.h.
#include "evaluator/depthnet/torch_unet.h"

#include <string>

namespace codedvo::depthnet {
namespace {

namespace F = torch::nn::functional;

torch::nn::Conv2d Conv3x3(int64_t in, int64_t out) {
  return torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).stride(1).padding(1).bias(true));
}

// init_weights(net, "normal", gain 0.02) of unet.py.
void InitWeights(torch::nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& child : module.modules(/*include_self=*/false)) {
    if (auto* conv = child->as<torch::nn::Conv2d>()) {
      conv->weight.normal_(0.0, 0.02);
      if (conv->bias.defined()) conv->bias.zero_();
    } else if (auto* bn = child->as<torch::nn::BatchNorm2d>()) {
      bn->weight.normal_(1.0, 0.02);
      bn->bias.zero_();
    }
  }
}

}  // namespace

ConvBlockImpl::ConvBlockImpl(int64_t in, int64_t out) {
  conv_ = register_module(
      "conv", torch::nn::Sequential(Conv3x3(in, out), torch::nn::BatchNorm2d(out),
                                    torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true)),
                                    Conv3x3(out, out), torch::nn::BatchNorm2d(out),
                                    torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true))));
}

torch::Tensor ConvBlockImpl::forward(const torch::Tensor& x) {
  return conv_->forward(x);
}

UpConvImpl::UpConvImpl(int64_t in, int64_t out) {
  up_ = register_module(
      "up",
      torch::nn::Sequential(torch::nn::Upsample(torch::nn::UpsampleOptions()
                                                    .scale_factor(std::vector<double>{2.0, 2.0})
                                                    .mode(torch::kNearest)),
                            Conv3x3(in, out), torch::nn::BatchNorm2d(out),
                            torch::nn::ReLU(torch::nn::ReLUOptions().inplace(true))));
}

torch::Tensor UpConvImpl::forward(const torch::Tensor& x) {
  return up_->forward(x);
}

UNetImpl::UNetImpl(const UNetOptions& options) {
  options.Check();
  const int64_t w = options.width;
  register_module("Maxpool", pool_);
  int64_t in = options.input_channels;
  for (int level = 0; level < 5; ++level) {
    conv_[level] = register_module("Conv" + std::to_string(level + 1), ConvBlock(in, w << level));
    in = w << level;
  }
  for (int step = 0; step < 4; ++step) {
    const int level = 4 - step;  // Up5 takes level 4 (16w) to level 3 (8w).
    const std::string name = std::to_string(level + 1);
    up_[step] = register_module("Up" + name, UpConv(w << level, w << (level - 1)));
    up_conv_[step] = register_module("Up_conv" + name, ConvBlock(w << level, w << (level - 1)));
  }
  head_ = register_module(
      "Conv_1x1", torch::nn::Conv2d(torch::nn::Conv2dOptions(w, 1, 1).stride(1).padding(0)));
  InitWeights(*this);
}

torch::Tensor UNetImpl::forward(const torch::Tensor& x) {
  torch::Tensor skips[5];
  skips[0] = conv_[0]->forward(x);
  for (int level = 1; level < 5; ++level)
    skips[level] = conv_[level]->forward(pool_->forward(skips[level - 1]));
  torch::Tensor d = skips[4];
  for (int step = 0; step < 4; ++step) {
    const torch::Tensor up = up_[step]->forward(d);
    d = up_conv_[step]->forward(torch::cat({skips[3 - step], up}, 1));
  }
  return head_->forward(d);
}

torch::Tensor ForwardPadded(UNet& net, const torch::Tensor& x) {
  const int64_t height = x.size(2), width = x.size(3);
  const int64_t pad_bottom = UNetPaddedSize(static_cast<int>(height)) - height;
  const int64_t pad_right = UNetPaddedSize(static_cast<int>(width)) - width;
  if (pad_bottom == 0 && pad_right == 0) return net->forward(x);
  const torch::Tensor padded =
      F::pad(x, F::PadFuncOptions({0, pad_right, 0, pad_bottom}).mode(torch::kReplicate));
  return net->forward(padded).slice(2, 0, height).slice(3, 0, width);
}

int64_t TrainableParameterCount(const torch::nn::Module& module) {
  int64_t count = 0;
  for (const torch::Tensor& p : module.parameters())
    if (p.requires_grad()) count += p.numel();
  return count;
}

torch::Tensor DepthLossTensor(const torch::Tensor& prediction_m,
                              const torch::Tensor& ground_truth_m,
                              const DepthLossOptions& options) {
  options.Check();
  const torch::Tensor prediction = prediction_m.reshape(ground_truth_m.sizes());
  const torch::Tensor valid = (ground_truth_m > 0) & (ground_truth_m <= options.max_depth_m);
  const torch::Tensor error =
      torch::where(valid, prediction - ground_truth_m, torch::zeros_like(prediction));
  torch::Tensor sum, divisor;
  if (options.kind == LossKind::kL1) {
    sum = error.abs().sum();
    divisor = valid.sum().to(prediction.dtype());
  } else {
    // w = alpha^(-beta d), zero outside the valid pixels.
    const torch::Tensor w =
        torch::where(valid, torch::exp(-options.beta * std::log(options.alpha) * ground_truth_m),
                     torch::zeros_like(ground_truth_m));
    sum = (w * error * error).sum();
    divisor = options.normalisation == WeightNormalisation::kWeightSum
                  ? w.sum()
                  : valid.sum().to(prediction.dtype());
  }
  return sum / divisor.clamp_min(1e-12);
}

}  // namespace codedvo::depthnet
