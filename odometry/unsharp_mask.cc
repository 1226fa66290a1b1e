// Unsharp masking of CIELAB L*; see unsharp_mask.h.
//
// Speed: the colour conversions dominate, so they run in float, with the sRGB decode from a
// table when the value is an 8-bit code (PNG frames), and the cube root and the encode from
// interpolated tables (errors < 2e-5, a hundredth of an 8-bit step). Only L* changes, and a* = 500
// (f(X) - f(Y)), b* = 200 (f(Y) - f(Z)) do not, so the sharpened f(X), f(Y), f(Z) are the input's
// shifted by the same dL / 116: no cube root on the way back.
#include "odometry/unsharp_mask.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/error.h"
#include "core/srgb.h"

namespace codedvo::odometry {
namespace {

// sRGB primaries, D65 white (IEC 61966-2-1): linear RGB -> XYZ and back, the XYZ rows scaled by
// the white (X / Xn, Y / Yn, Z / Zn) so that f() applies directly.
constexpr double kWhite[3] = {0.95047, 1.0, 1.08883};  // D65, Y = 1.
constexpr double kRgbToXyz[3][3] = {{0.4124564, 0.3575761, 0.1804375},
                                    {0.2126729, 0.7151522, 0.0721750},
                                    {0.0193339, 0.1191920, 0.9503041}};
constexpr double kXyzToRgb[3][3] = {{3.2404542, -1.5371385, -0.4985314},
                                    {-0.9692660, 1.8760108, 0.0415560},
                                    {0.0556434, -0.2040259, 1.0572252}};
constexpr double kEpsilon = 216.0 / 24389.0, kKappa = 24389.0 / 27.0;  // CIE 15:2004.

// CIE f(t) = t^(1/3) above epsilon without libm's cbrtf (a third of the mask's time): linear
// interpolation in a table over [epsilon, 1.25] (t = Y / Yn of in-gamut colours stays below
// 1.09), error under 4e-6, cbrt beyond it.
class LabFTable {
 public:
  LabFTable() {
    for (int i = 0; i <= kSize; ++i)
      table_[i] = static_cast<float>(std::cbrt(kLow + (kHigh - kLow) * i / kSize));
  }
  float operator()(float t) const {
    if (t <= static_cast<float>(kEpsilon)) return (static_cast<float>(kKappa) * t + 16.0f) / 116.0f;
    const float x = (t - kLow) * kScale;
    if (x >= kSize) return std::cbrt(t);
    const int i = static_cast<int>(x);
    return table_[i] + (x - i) * (table_[i + 1] - table_[i]);
  }

 private:
  static constexpr int kSize = 8192;
  static constexpr float kLow = static_cast<float>(kEpsilon), kHigh = 1.25f;
  static constexpr float kScale = kSize / (kHigh - kLow);
  std::array<float, kSize + 1> table_;
};

float LabFInverse(float f) {
  const float t = f * f * f;
  return t > static_cast<float>(kEpsilon) ? t : (116.0f * f - 16.0f) / static_cast<float>(kKappa);
}

// sRGB decode: a table for the 256 8-bit codes, the formula otherwise.
class SrgbDecoder {
 public:
  SrgbDecoder() {
    for (int c = 0; c < 256; ++c) {
      code_value_[c] = c / 255.0f;
      table_[c] = SrgbToLinear(code_value_[c]);
    }
  }
  float operator()(float v) const {
    v = std::clamp(v, 0.0f, 1.0f);
    const int code = static_cast<int>(v * 255.0f + 0.5f);
    return code_value_[code] == v ? table_[code] : SrgbToLinear(v);
  }

 private:
  std::array<float, 256> code_value_;  // c / 255, as the image readers make them.
  std::array<float, 256> table_;
};

// The conversion matrices in float, the white folded into RGB -> XYZ (rows divided by Xn, Yn,
// Zn) and XYZ -> RGB (columns multiplied by them): the per-pixel work stays in float.
struct Matrices {
  float to_xyz[3][3], to_rgb[3][3];
  Matrices() {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        to_xyz[r][c] = static_cast<float>(kRgbToXyz[r][c] / kWhite[r]);
        to_rgb[r][c] = static_cast<float>(kXyzToRgb[r][c] * kWhite[c]);
      }
  }
};

// sRGB encode of [0, 1] by linear interpolation in a 4097-entry table (the linear segment
// below 0.0031308 is exact).
class SrgbEncoder {
 public:
  SrgbEncoder() {
    for (int i = 0; i <= kSize; ++i)
      table_[i] = LinearToSrgb(static_cast<float>(i) / kSize);
  }
  float operator()(float v) const {
    v = std::clamp(v, 0.0f, 1.0f);
    if (v <= 0.0031308f) return 12.92f * v;
    const float x = v * kSize;
    const int i = std::min(static_cast<int>(x), kSize - 1);
    return table_[i] + (x - i) * (table_[i + 1] - table_[i]);
  }

 private:
  static constexpr int kSize = 4096;
  std::array<float, kSize + 1> table_;
};

struct LabF3 {
  float fx, fy, fz;  // f(X / Xn), f(Y / Yn), f(Z / Zn); L* = 116 fy - 16.
};

LabF3 ToLabF(const float* srgb, const SrgbDecoder& decode, const LabFTable& lab_f,
             const Matrices& m) {
  float lin[3], f[3];
  for (int c = 0; c < 3; ++c)
    lin[c] = decode(srgb[c]);
  for (int r = 0; r < 3; ++r)
    f[r] = lab_f(m.to_xyz[r][0] * lin[0] + m.to_xyz[r][1] * lin[1] + m.to_xyz[r][2] * lin[2]);
  return {f[0], f[1], f[2]};
}

void FromLabF(const LabF3& f, const SrgbEncoder& encode, const Matrices& m, float* srgb) {
  const float xyz[3] = {LabFInverse(f.fx), LabFInverse(f.fy), LabFInverse(f.fz)};
  for (int r = 0; r < 3; ++r)
    srgb[r] = encode(m.to_rgb[r][0] * xyz[0] + m.to_rgb[r][1] * xyz[1] + m.to_rgb[r][2] * xyz[2]);
}

// fspecial('gaussian', 2 ceil(2 sigma) + 1, sigma) is the outer product of this kernel.
std::vector<float> GaussianKernel(double sigma) {
  const int half = static_cast<int>(std::ceil(2.0 * sigma));
  std::vector<double> k(2 * half + 1);
  double sum = 0.0;
  for (int i = -half; i <= half; ++i)
    sum += k[i + half] = std::exp(-0.5 * i * i / (sigma * sigma));
  std::vector<float> normalised(k.size());
  for (size_t i = 0; i < k.size(); ++i)
    normalised[i] = static_cast<float>(k[i] / sum);
  return normalised;
}

// Horizontal pass with replicated borders; the interior runs without clamps.
std::vector<float> BlurRows(const std::vector<float>& in, int width, int height,
                            const std::vector<float>& k) {
  const int half = static_cast<int>(k.size() / 2);
  std::vector<float> out(in.size());
  for (int y = 0; y < height; ++y) {
    const float* row = &in[static_cast<size_t>(y) * width];
    float* dst = &out[static_cast<size_t>(y) * width];
    for (int x = 0; x < width; ++x) {
      float s = 0.0f;
      if (x >= half && x < width - half) {
        for (size_t i = 0; i < k.size(); ++i)
          s += k[i] * row[x - half + static_cast<int>(i)];
      } else {
        for (int i = -half; i <= half; ++i)
          s += k[i + half] * row[std::clamp(x + i, 0, width - 1)];
      }
      dst[x] = s;
    }
  }
  return out;
}

// Vertical pass with replicated borders, a whole row at a time (column walks miss the cache).
std::vector<float> BlurColumns(const std::vector<float>& in, int width, int height,
                               const std::vector<float>& k) {
  const int half = static_cast<int>(k.size() / 2);
  std::vector<float> out(in.size(), 0.0f);
  for (int y = 0; y < height; ++y) {
    float* dst = &out[static_cast<size_t>(y) * width];
    for (int i = -half; i <= half; ++i) {
      const float w = k[i + half];
      const float* src = &in[static_cast<size_t>(std::clamp(y + i, 0, height - 1)) * width];
      for (int x = 0; x < width; ++x)
        dst[x] += w * src[x];
    }
  }
  return out;
}

}  // namespace

void UnsharpOptions::Check() const {
  Ensure(std::isfinite(radius) && radius > 0.0 && radius <= 20.0,
         "unsharp: radius must be in (0, 20] pixels");
  Ensure(std::isfinite(amount) && amount >= 0.0 && amount <= 10.0,
         "unsharp: amount must be in [0, 10]");
}

OptionTable<UnsharpOptions> UnsharpOptions::Table() {
  using O = UnsharpOptions;
  OptionTable<O> t;
  t.Add("enabled", &O::enabled, "Sharpen the luminance before feature extraction");
  t.Add("radius", &O::radius, "Unsharp mask Gaussian standard deviation, pixels");
  t.Add("amount", &O::amount, "Unsharp mask strength");
  return t;
}

// In double, from the definitions: the reference the fast path is tested against.
double SrgbToLightness(double r, double g, double b) {
  const double c[3] = {r, g, b};
  double y = 0.0;
  for (int i = 0; i < 3; ++i)
    y += kRgbToXyz[1][i] * SrgbToLinear(static_cast<float>(std::clamp(c[i], 0.0, 1.0)));
  const double f = y > kEpsilon ? std::cbrt(y) : (kKappa * y + 16.0) / 116.0;
  return 116.0 * f - 16.0;
}

namespace {

// The mask's per-pixel work, the result handed pixel by pixel to put(p, rgb).
template <typename Put>
void Sharpen(const Image& srgb, const UnsharpOptions& options, Put put) {
  options.Check();
  Ensure(srgb.channels == 3, "unsharp: expected a 3-channel sRGB image, got " +
                                 std::to_string(srgb.channels) + " channels");
  const size_t n = srgb.PixelCount();
  const SrgbDecoder decode;
  const LabFTable lab_f;
  const Matrices m;
  std::vector<LabF3> lab(n);
  std::vector<float> lightness(n);
  for (size_t p = 0; p < n; ++p) {
    lab[p] = ToLabF(&srgb.pixels[3 * p], decode, lab_f, m);
    lightness[p] = 116.0f * lab[p].fy - 16.0f;
  }
  const std::vector<float> k = GaussianKernel(options.radius);
  const std::vector<float> blurred =
      BlurColumns(BlurRows(lightness, srgb.width, srgb.height, k), srgb.width, srgb.height, k);
  const SrgbEncoder encode;
  const float amount = static_cast<float>(options.amount);
  for (size_t p = 0; p < n; ++p) {
    const float sharp =
        std::clamp(lightness[p] + amount * (lightness[p] - blurred[p]), 0.0f, 100.0f);
    const float shift = (sharp - lightness[p]) / 116.0f;
    float rgb[3];
    FromLabF({lab[p].fx + shift, lab[p].fy + shift, lab[p].fz + shift}, encode, m, rgb);
    put(p, rgb);
  }
}

}  // namespace

Image UnsharpMask(const Image& srgb, const UnsharpOptions& options) {
  Image out(srgb.width, srgb.height, 3);
  Sharpen(srgb, options,
          [&](size_t p, const float* rgb) { std::copy(rgb, rgb + 3, &out.pixels[3 * p]); });
  return out;
}

std::vector<uint8_t> UnsharpLuma(const Image& srgb, const UnsharpOptions& options) {
  std::vector<uint8_t> luma(srgb.PixelCount());
  Sharpen(srgb, options, [&](size_t p, const float* rgb) { luma[p] = LumaCode(rgb); });
  return luma;
}

}  // namespace codedvo::odometry
