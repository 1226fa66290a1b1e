// The U-Net of unet.h as a libtorch module, with the released code's module names (Conv1 ...
// Conv5, Up5 / Up_conv5 ... Up2 / Up_conv2, Conv_1x1; conv and up inside), so that the
// parameter names match its state_dict; and the losses of depth_losses.h on tensors.
// Includes torch/torch.h (about 30 s a file to compile): include it only from the depth net's
// own .cc files and their tests, never from a public header.
#pragma once

#include <functional>

#include <torch/torch.h>

#include "evaluator/depthnet/depth_losses.h"
#include "evaluator/depthnet/unet.h"

namespace codedvo::depthnet {

// 3x3 conv + BatchNorm + ReLU, twice (unet.py conv_block).
class ConvBlockImpl : public torch::nn::Module {
 public:
  ConvBlockImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Sequential conv_;
};
TORCH_MODULE(ConvBlock);

// Nearest upsampling x2, then 3x3 conv + BatchNorm + ReLU (unet.py up_conv).
class UpConvImpl : public torch::nn::Module {
 public:
  UpConvImpl(int64_t in, int64_t out);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Sequential up_;
};
TORCH_MODULE(UpConv);

class UNetImpl : public torch::nn::Module {
 public:
  // Builds the net and initialises it as the released code's init_weights(net) does: conv
  // weights ~ N(0, 0.02), BatchNorm scales ~ N(1, 0.02), biases 0, from torch's generator (seed
  // it with torch::manual_seed first for a reproducible net). Throws as options.Check().
  explicit UNetImpl(const UNetOptions& options);
  // x: N x input_channels x H x W with H and W multiples of kUNetSizeMultiple; returns
  // N x 1 x H x W metric depth.
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::MaxPool2d pool_{torch::nn::MaxPool2dOptions(2).stride(2)};
  ConvBlock conv_[5] = {nullptr, nullptr, nullptr, nullptr, nullptr};
  UpConv up_[4] = {nullptr, nullptr, nullptr, nullptr};          // Up5, Up4, Up3, Up2.
  ConvBlock up_conv_[4] = {nullptr, nullptr, nullptr, nullptr};  // Up_conv5 ... Up_conv2.
  torch::nn::Conv2d head_{nullptr};
};
TORCH_MODULE(UNet);

// The net for inference, each BatchNorm folded into the convolution before it with the running
// statistics: for a conv (W, b) then BatchNorm (gamma, beta, mean mu, variance v, eps),
//   W' = W gamma / sqrt(v + eps),   b' = (b - mu) gamma / sqrt(v + eps) + beta,
// so that conv'(x) = BN(conv(x)) in eval mode, with one pass over the activations fewer per
// layer. Weights are kept channels-last (NHWC), which oneDNN's CPU convolutions run fastest.
class FoldedUNet {
 public:
  // A copy of net's weights, folded; net may change afterwards without affecting it.
  explicit FoldedUNet(UNetImpl& net);
  // As UNetImpl::forward in eval mode; call under no-grad or inference mode.
  torch::Tensor Forward(const torch::Tensor& x) const;

 private:
  struct Conv {
    torch::Tensor weight, bias;
  };
  Conv encoder_[5][2], up_[4], decoder_[4][2], head_;
};

// forward's output for x of any size: x is padded on the bottom and right by replication up to
// multiples of kUNetSizeMultiple, and the output cropped back to x's size.
torch::Tensor ForwardPadded(const std::function<torch::Tensor(const torch::Tensor&)>& forward,
                            const torch::Tensor& x);
torch::Tensor ForwardPadded(UNet& net, const torch::Tensor& x);

// The number of elements of every trainable parameter of the module.
int64_t TrainableParameterCount(const torch::nn::Module& module);

// DepthLoss of depth_losses.h on N x 1 x H x W (or N x H x W) tensors, differentiable in
// prediction, averaged over the batch's valid pixels pooled (one divisor for the batch, as the
// released code's loss over a batch). 0 (with a gradient of zeros) when none is valid.
torch::Tensor DepthLossTensor(const torch::Tensor& prediction_m,
                              const torch::Tensor& ground_truth_m, const DepthLossOptions& options);

}  // namespace codedvo::depthnet
