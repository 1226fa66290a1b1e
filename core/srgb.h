// sRGB transfer function (IEC 61966-2-1). Used only at 8/16-bit file boundaries: the pipeline
// itself works on linear values.
#pragma once

#include <cmath>

namespace codedvo {

// Encoded sRGB value in [0, 1] to linear.
inline float SrgbToLinear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

// Linear value in [0, 1] to encoded sRGB.
inline float LinearToSrgb(float v) {
  return v <= 0.0031308f ? v * 12.92f : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
}

}  // namespace codedvo
