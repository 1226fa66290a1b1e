// Unsharp masking of the luminance, as MATLAB's imsharpen (the CodedVO paper sharpens its coded
// images with it before ORB-SLAM2 extracts features):
//   L' = L + amount (L - G_sigma * L),   sigma = radius,
// on CIELAB L* only (a*, b* unchanged), G_sigma the normalised Gaussian on a square window of
// side 2 ceil(2 sigma) + 1 (fspecial('gaussian')), borders replicated (imfilter 'replicate'),
// threshold 0. RGB <-> L*a*b* is sRGB (IEC 61966-2-1) with the D65 white, as rgb2lab; the
// result is clipped to [0, 1].
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/image.h"
#include "core/option_table.h"

namespace codedvo::odometry {

struct UnsharpOptions {
  bool enabled = true;  // Sharpen before feature extraction (--no-unsharp: off).
  double radius = 1.0;  // Standard deviation of the Gaussian, pixels.
  double amount = 0.8;  // Strength: the weight of L - G * L.

  // Throws codedvo::Error naming the field unless 0 < radius <= 20 and 0 <= amount <= 10.
  void Check() const;
  static OptionTable<UnsharpOptions> Table();
};

// CIELAB L* (0..100) of an sRGB-encoded colour in [0, 1] (D65).
double SrgbToLightness(double r, double g, double b);

// srgb (3 channels, sRGB-encoded values in [0, 1]) sharpened as above. Throws unless srgb has 3
// channels and options pass Check.
Image UnsharpMask(const Image& srgb, const UnsharpOptions& options);

// The 8-bit Rec. 601 luma (LumaCode) of UnsharpMask(srgb, options), row-major, without making
// the sharpened colour image: what the trackers read.
std::vector<uint8_t> UnsharpLuma(const Image& srgb, const UnsharpOptions& options);

// round(255 (0.299 r + 0.587 g + 0.114 b)) of sRGB-encoded rgb in [0, 1], clamped: the grey
// level cv::cvtColor and ORB-SLAM2 give a colour pixel.
inline uint8_t LumaCode(const float* rgb) {
  const double luma = 0.299 * rgb[0] + 0.587 * rgb[1] + 0.114 * rgb[2];
  // Rounding half up after the clamp, as lround there, without its libm call.
  return static_cast<uint8_t>(std::clamp(255.0 * luma, 0.0, 255.0) + 0.5);
}

}  // namespace codedvo::odometry
