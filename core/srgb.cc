#include "core/srgb.h"

#include <algorithm>

namespace codedvo {
namespace {

// Inverse of the encode curve in double precision.
double DecodeExact(double s) {
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

}  // namespace

Srgb8Encoder::Srgb8Encoder() {
  for (int i = 0; i < 255; ++i) {
    const double exact = DecodeExact((i + 0.5) / 255.0);
    float t = static_cast<float>(exact);
    if (t < exact) t = std::nextafter(t, 1.0f);
    thresholds_[i] = t;
  }
  const uint32_t one_bits = 0x3f800000u;  // 1.0f: larger values never reach the table.
  start_.resize((one_bits >> kShift) + 1);
  for (uint32_t b = 0; b < start_.size(); ++b) {
    float smallest;
    const uint32_t bits = b << kShift;
    std::memcpy(&smallest, &bits, sizeof(smallest));
    start_[b] = static_cast<uint8_t>(
        std::upper_bound(thresholds_.begin(), thresholds_.end(), smallest) - thresholds_.begin());
  }
}

}  // namespace codedvo
