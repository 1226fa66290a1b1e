// The U-Net's options and parameter count; see unet.h.
#include "evaluator/depthnet/unet.h"

#include <string>

#include "core/error.h"

namespace codedvo::depthnet {
namespace {

int64_t ConvBlockParameters(int64_t in, int64_t out) {
  return (9 * in * out + out + 2 * out) + (9 * out * out + out + 2 * out);
}

int64_t UpConvParameters(int64_t in, int64_t out) {
  return 9 * in * out + out + 2 * out;
}

}  // namespace

void UNetOptions::Check() const {
  Ensure(width >= 1 && width <= 256,
         "unet options: width must be in [1, 256], got " + std::to_string(width));
  Ensure(input_channels >= 1 && input_channels <= 8,
         "unet options: input_channels must be in [1, 8], got " + std::to_string(input_channels));
}

OptionTable<UNetOptions> UNetOptions::Table() {
  using O = UNetOptions;
  OptionTable<O> t;
  t.Add("width", &O::width, "Base width: channels of the first level (64: the paper's net)");
  t.Add("input_channels", &O::input_channels, "Input channels (3: RGB in [0, 1])");
  return t;
}

int64_t UNetParameterCount(const UNetOptions& options) {
  options.Check();
  const int64_t w = options.width;
  int64_t total = ConvBlockParameters(options.input_channels, w);
  for (int64_t level = 1; level < 5; ++level)  // Encoder: w -> 2w -> ... -> 16w.
    total += ConvBlockParameters(w << (level - 1), w << level);
  for (int64_t level = 4; level >= 1; --level)  // Decoder: 16w -> 8w -> ... -> w.
    total += UpConvParameters(w << level, w << (level - 1)) +
             ConvBlockParameters(w << level, w << (level - 1));
  return total + w + 1;  // Head: 1x1 conv to one channel.
}

}  // namespace codedvo::depthnet
