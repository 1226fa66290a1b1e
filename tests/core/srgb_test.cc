// Srgb8Encoder against the sRGB curve in double precision.
#include "core/srgb.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace codedvo {
namespace {

// The nearest 8-bit code to 255 s(v), s the encode curve in double precision.
int ReferenceCode(float v) {
  const double x = std::clamp(static_cast<double>(v), 0.0, 1.0);
  const double s = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
  return static_cast<int>(std::floor(s * 255.0 + 0.5));
}

TEST(Srgb8Encoder, MatchesTheCurveOnASweepAndAtEveryHalfCode) {
  const Srgb8Encoder encode;
  int mismatches = 0;
  for (int i = 0; i <= 1 << 20; ++i) {  // Every 2^-20 of [0, 1].
    const float v = static_cast<float>(i) / (1 << 20);
    mismatches += encode(v) != ReferenceCode(v);
  }
  EXPECT_EQ(mismatches, 0);
  // Either side of each half code: one float below stays, one above moves up.
  for (int code = 0; code < 255; ++code) {
    const double s = (code + 0.5) / 255.0;
    const double exact = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
    const float below = std::nextafter(static_cast<float>(exact), 0.0f);
    const float above = std::nextafter(static_cast<float>(exact), 1.0f);
    EXPECT_EQ(encode(below), code) << "code " << code;
    EXPECT_EQ(encode(above), code + 1) << "code " << code;
  }
}

TEST(Srgb8Encoder, ClampsAndMapsNonFiniteToZero) {
  const Srgb8Encoder encode;
  EXPECT_EQ(encode(-0.5f), 0);
  EXPECT_EQ(encode(0.0f), 0);
  EXPECT_EQ(encode(1.0f), 255);
  EXPECT_EQ(encode(7.0f), 255);
  EXPECT_EQ(encode(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(encode(std::numeric_limits<float>::infinity()), 0);
  EXPECT_EQ(encode(0.5f), 188);  // s(0.5) = 0.7354, x 255 = 187.5 + 0.03.
  EXPECT_EQ(encode(0.18f), 118);
}

}  // namespace
}  // namespace codedvo
