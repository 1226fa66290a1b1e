// sRGB transfer function (IEC 61966-2-1). Used only at 8/16-bit file boundaries: the pipeline
// itself works on linear values.
//   encode: s = 12.92 v (v <= 0.0031308), 1.055 v^(1/2.4) - 0.055 otherwise
//   decode: v = s / 12.92 (s <= 0.04045), ((s + 0.055) / 1.055)^2.4 otherwise
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace codedvo {

// Encoded sRGB value in [0, 1] to linear.
inline float SrgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

// Linear value in [0, 1] to encoded sRGB.
inline float LinearToSrgb(float v) {
  return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

// Linear values to 8-bit sRGB code values without a pow per value: code(v) is the nearest code
// to 255 s(v) for v clamped to [0, 1] (NaN gives 0), found by comparing v with the 255 exact
// (double-precision) linear values where s crosses a half code, (i + 0.5) / 255. A table indexed
// by v's top float bits gives a start code that is at most a step or two below. Building one
// costs about 50 microseconds, so writers make one per image; it holds no shared state.
class Srgb8Encoder {
 public:
  Srgb8Encoder();

  uint8_t operator()(float v) const {
    if (!(v > 0.0f) || v == kInfinity) return 0;  // NaN, negative, zero, infinite.
    if (v >= 1.0f) return 255;
    uint32_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    unsigned code = start_[bits >> kShift];
    while (code < 255 && v >= thresholds_[code])
      ++code;
    return static_cast<uint8_t>(code);
  }

 private:
  static constexpr int kShift = 15;  // Buckets keep 8 mantissa bits: 0.4 % wide.
  static constexpr float kInfinity = std::numeric_limits<float>::infinity();
  std::array<float, 255> thresholds_;  // Smallest float >= the linear value of code i + 0.5.
  std::vector<uint8_t> start_;         // Per bucket: the code of its smallest value.
};

}  // namespace codedvo
