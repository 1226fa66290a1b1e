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

namespace {

// The tensor of the module's parameter or buffer of this name (the released code's names).
torch::Tensor Named(UNetImpl& net, const std::string& name) {
  if (const torch::Tensor* p = net.named_parameters().find(name)) return p->detach();
  if (const torch::Tensor* b = net.named_buffers().find(name)) return b->detach();
  throw std::logic_error("U-Net has no tensor " + name);
}

// Conv `conv` followed by BatchNorm `bn` (prefixes of their names), folded (torch_unet.h).
template <typename Conv>
Conv Fold(UNetImpl& net, const std::string& conv, const std::string& bn) {
  constexpr double kEps = 1e-5;  // torch::nn::BatchNorm2d's default.
  const torch::Tensor scale =
      Named(net, bn + ".weight") / torch::sqrt(Named(net, bn + ".running_var") + kEps);
  const torch::Tensor weight = Named(net, conv + ".weight") * scale.reshape({-1, 1, 1, 1});
  const torch::Tensor bias =
      (Named(net, conv + ".bias") - Named(net, bn + ".running_mean")) * scale +
      Named(net, bn + ".bias");
  return {weight.contiguous(torch::MemoryFormat::ChannelsLast), bias.clone()};
}

}  // namespace

FoldedUNet::FoldedUNet(UNetImpl& net) {
  torch::NoGradGuard no_grad;
  auto block = [&](const std::string& name, Conv* pair) {
    pair[0] = Fold<Conv>(net, name + ".conv.0", name + ".conv.1");
    pair[1] = Fold<Conv>(net, name + ".conv.3", name + ".conv.4");
  };
  for (int level = 0; level < 5; ++level)
    block("Conv" + std::to_string(level + 1), encoder_[level]);
  for (int step = 0; step < 4; ++step) {
    const std::string name = std::to_string(5 - step);
    up_[step] = Fold<Conv>(net, "Up" + name + ".up.1", "Up" + name + ".up.2");
    block("Up_conv" + name, decoder_[step]);
  }
  head_ = {Named(net, "Conv_1x1.weight").contiguous(torch::MemoryFormat::ChannelsLast),
           Named(net, "Conv_1x1.bias").clone()};
}

torch::Tensor FoldedUNet::Forward(const torch::Tensor& input) const {
  auto conv = [](const torch::Tensor& x, const Conv& c, int64_t padding) {
    return torch::conv2d(x, c.weight, c.bias, 1, padding);
  };
  auto conv_relu = [&](const torch::Tensor& x, const Conv& c) { return conv(x, c, 1).relu_(); };
  auto block = [&](const torch::Tensor& x, const Conv* pair) {
    return conv_relu(conv_relu(x, pair[0]), pair[1]);
  };
  torch::Tensor skips[5];
  skips[0] = block(input.contiguous(torch::MemoryFormat::ChannelsLast), encoder_[0]);
  for (int level = 1; level < 5; ++level)
    skips[level] = block(torch::max_pool2d(skips[level - 1], 2, 2), encoder_[level]);
  torch::Tensor d = skips[4];
  for (int step = 0; step < 4; ++step) {
    const torch::Tensor up =
        conv_relu(torch::upsample_nearest2d(d, std::vector<int64_t>{d.size(2) * 2, d.size(3) * 2}),
                  up_[step]);
    d = block(torch::cat({skips[3 - step], up}, 1), decoder_[step]);
  }
  return conv(d, head_, 0).contiguous();
}

torch::Tensor ForwardPadded(const std::function<torch::Tensor(const torch::Tensor&)>& forward,
                            const torch::Tensor& x) {
  const int64_t height = x.size(2), width = x.size(3);
  const int64_t pad_bottom = UNetPaddedSize(static_cast<int>(height)) - height;
  const int64_t pad_right = UNetPaddedSize(static_cast<int>(width)) - width;
  if (pad_bottom == 0 && pad_right == 0) return forward(x);
  const torch::Tensor padded =
      F::pad(x, F::PadFuncOptions({0, pad_right, 0, pad_bottom}).mode(torch::kReplicate));
  return forward(padded).slice(2, 0, height).slice(3, 0, width);
}

torch::Tensor ForwardPadded(UNet& net, const torch::Tensor& x) {
  return ForwardPadded([&](const torch::Tensor& in) { return net->forward(in); }, x);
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
