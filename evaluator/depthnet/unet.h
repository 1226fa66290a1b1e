// The CodedVO depth network: the released code's U-Net (../shared/peers/codedvo/unet.py,
// U_Net, itself after LeeJunHyun/Image_Segmentation), at a configurable base width w.
//
// - Conv block (in, out): 3x3 conv (bias) + BatchNorm + ReLU, twice.
// - Encoder: conv blocks 3 -> w, w -> 2w, 2w -> 4w, 4w -> 8w, 8w -> 16w, with 2x2 max-pooling
//   before each but the first.
// - Decoder step (in, out): nearest upsampling x2, 3x3 conv (bias) + BatchNorm + ReLU to out,
//   concatenated after the skip of the same level (torch.cat((skip, up))), then a conv block
//   2 out -> out; four steps from 16w back to w.
// - Head: a 1x1 conv (bias) to one channel of metric depth, no activation (the released
//   code's MetricDepth experiments).
// Parameters (weights, biases, BatchNorm's scale and shift; running statistics are buffers):
//   block(i, o) = 9 i o + o + 2 o + 9 o o + o + 2 o,  up(i, o) = 9 i o + o + 2 o,
//   total = sum of the five encoder blocks, the four steps' up and block, and the head w + 1.
// At w = 64: 34,527,041, the released code's count_parameters(U_Net()).
//
// This header has no libtorch in it: the network itself is in torch_unet.h, inside the
// evaluator only.
#pragma once

#include <cstdint>

#include "core/option_table.h"

namespace codedvo::depthnet {

struct UNetOptions {
  int width = 64;          // Base width w: 64 is the paper's net; 16 or 32 are compact for CPU.
  int input_channels = 3;  // Coded or all-in-focus RGB, scaled to [0, 1].
  // Throws naming the field unless width is in [1, 256] and input_channels in [1, 8].
  void Check() const;
  // Both fields, one line each: JSON keys (the field names), help and flags.
  static OptionTable<UNetOptions> Table();
};

// The trainable parameter count of the U-Net with these options, from the formula above.
int64_t UNetParameterCount(const UNetOptions& options);

// Input sizes must be multiples of this (four 2x2 poolings); others are padded up to one.
inline constexpr int kUNetSizeMultiple = 16;

// The padded size of a side of n pixels: n rounded up to a multiple of kUNetSizeMultiple.
inline int UNetPaddedSize(int n) {
  return (n + kUNetSizeMultiple - 1) / kUNetSizeMultiple * kUNetSizeMultiple;
}

}  // namespace codedvo::depthnet
