// Unsharp masking of CIELAB L*; see unsharp_mask.h.
//
// Speed: the colour conversions dominate, so they run in float, over blocks of pixels in loops
// without tables or calls that the compiler vectorises: the cube root is a bit-level first
// guess and three Newton steps (relative error ~1e-7), and the sRGB encode v^(1/2.4) is
// c sqrt(sqrt(c)) with c = v^(1/3) (1/3 + 1/12 = 5/12). The sRGB decode is a table when the
// value is an 8-bit code (PNG frames). Only L* changes, and a* = 500 (f(X) - f(Y)),
// b* = 200 (f(Y) - f(Z)) do not, so the sharpened f(X), f(Y), f(Z) are the input's shifted by
// the same dL / 116: no cube root on the way back but the encode's.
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

// t^(1/3) for t >= 0 (0 gives 0) as t y^2 with y = t^(-1/3): a bit-level first guess (the
// float's bits divided by -3 about the exponent bias), then three Newton steps
// y <- y (4 - t y^3) / 3, which need no division (relative error ~1e-7 from ~4 %).
inline float CubeRoot(float t) {
  uint32_t bits;
  std::memcpy(&bits, &t, sizeof bits);
  bits = 0x54a2fa8cu - bits / 3;
  float y;
  std::memcpy(&y, &bits, sizeof y);
  y = y * (4.0f - t * y * y * y) * (1.0f / 3.0f);
  y = y * (4.0f - t * y * y * y) * (1.0f / 3.0f);
  y = y * (4.0f - t * y * y * y) * (1.0f / 3.0f);
  return t * y * y;
}

// CIE f(t): t^(1/3) above epsilon, the linear segment below.
inline float LabF(float t) {
  const float linear = (static_cast<float>(kKappa) * t + 16.0f) / 116.0f;
  const float cube_root = CubeRoot(std::max(t, 0.0f));
  return t > static_cast<float>(kEpsilon) ? cube_root : linear;
}

inline float LabFInverse(float f) {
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

// sRGB encode of v clamped to [0, 1] (IEC 61966-2-1).
inline float SrgbEncode(float v) {
  v = std::clamp(v, 0.0f, 1.0f);
  const float c = CubeRoot(v);
  const float curve = 1.055f * c * std::sqrt(std::sqrt(c)) - 0.055f;
  return v <= 0.0031308f ? 12.92f * v : curve;
}

// AVX2 clones of the vectorised loops where the CPU has it (8 floats a step, not SSE2's 4). Only
// element-wise arithmetic and sqrt, which are exact, and no FMA (avx2 does not enable fma), so
// every clone gives the same bytes.
#define CODEDVO_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))

constexpr size_t kBlock = 256;  // Pixels per vectorised block.

// f(X / Xn), f(Y / Yn), f(Z / Zn) of every pixel of srgb (L* = 116 fy - 16).
CODEDVO_VECTOR_CLONES
void ToLabF(const Image& srgb, const Matrices& m, std::vector<float>* fx, std::vector<float>* fy,
            std::vector<float>* fz) {
  const size_t n = srgb.PixelCount();
  const SrgbDecoder decode;
  fx->resize(n);
  fy->resize(n);
  fz->resize(n);
  float lin[3][kBlock];
  for (size_t begin = 0; begin < n; begin += kBlock) {
    const size_t count = std::min(kBlock, n - begin);
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < 3; ++c)
        lin[c][i] = decode(srgb.pixels[3 * (begin + i) + c]);
    float* out[3] = {fx->data() + begin, fy->data() + begin, fz->data() + begin};
    for (int r = 0; r < 3; ++r) {
      const float m0 = m.to_xyz[r][0], m1 = m.to_xyz[r][1], m2 = m.to_xyz[r][2];
      for (size_t i = 0; i < count; ++i)
        out[r][i] = LabF(m0 * lin[0][i] + m1 * lin[1][i] + m2 * lin[2][i]);
    }
  }
}

// The sRGB colour of pixels [begin, begin + count) with f shifted by shift[i], into rgb[c][i].
CODEDVO_VECTOR_CLONES
void FromLabF(const float* fx, const float* fy, const float* fz, const float* shift, size_t count,
              const Matrices& m, float (*rgb)[kBlock]) {
  float xyz[3][kBlock];
  for (size_t i = 0; i < count; ++i) {
    xyz[0][i] = LabFInverse(fx[i] + shift[i]);
    xyz[1][i] = LabFInverse(fy[i] + shift[i]);
    xyz[2][i] = LabFInverse(fz[i] + shift[i]);
  }
  for (int r = 0; r < 3; ++r) {
    const float m0 = m.to_rgb[r][0], m1 = m.to_rgb[r][1], m2 = m.to_rgb[r][2];
    for (size_t i = 0; i < count; ++i)
      rgb[r][i] = SrgbEncode(m0 * xyz[0][i] + m1 * xyz[1][i] + m2 * xyz[2][i]);
  }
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

// Horizontal pass with replicated borders: the interior a tap at a time over the row (a loop
// the compiler vectorises), the borders with clamps.
CODEDVO_VECTOR_CLONES
std::vector<float> BlurRows(const std::vector<float>& in, int width, int height,
                            const std::vector<float>& k) {
  const int half = static_cast<int>(k.size() / 2);
  std::vector<float> out(in.size(), 0.0f);
  for (int y = 0; y < height; ++y) {
    const float* row = &in[static_cast<size_t>(y) * width];
    float* dst = &out[static_cast<size_t>(y) * width];
    for (int i = 0; i < static_cast<int>(k.size()); ++i) {
      const float w = k[i];
      const float* src = row + i - half;
      for (int x = half; x < width - half; ++x)
        dst[x] += w * src[x];
    }
    for (int x = 0; x < width; ++x) {
      if (x >= half && x < width - half) continue;
      float sum = 0.0f;
      for (int i = -half; i <= half; ++i)
        sum += k[i + half] * row[std::clamp(x + i, 0, width - 1)];
      dst[x] = sum;
    }
  }
  return out;
}

// Vertical pass with replicated borders, a whole row at a time (column walks miss the cache).
CODEDVO_VECTOR_CLONES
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

// The mask's per-pixel work, the result handed over a block at a time: put(begin, count, rgb)
// with rgb[c][i] the colour of pixel begin + i.
template <typename Put>
void Sharpen(const Image& srgb, const UnsharpOptions& options, Put put) {
  options.Check();
  Ensure(srgb.channels == 3, "unsharp: expected a 3-channel sRGB image, got " +
                                 std::to_string(srgb.channels) + " channels");
  const size_t n = srgb.PixelCount();
  const Matrices m;
  std::vector<float> fx, fy, fz;
  ToLabF(srgb, m, &fx, &fy, &fz);
  std::vector<float> lightness(n);
  for (size_t p = 0; p < n; ++p)
    lightness[p] = 116.0f * fy[p] - 16.0f;
  const std::vector<float> k = GaussianKernel(options.radius);
  const std::vector<float> blurred =
      BlurColumns(BlurRows(lightness, srgb.width, srgb.height, k), srgb.width, srgb.height, k);
  const float amount = static_cast<float>(options.amount);
  float shift[kBlock], rgb[3][kBlock];
  for (size_t begin = 0; begin < n; begin += kBlock) {
    const size_t count = std::min(kBlock, n - begin);
    for (size_t i = 0; i < count; ++i) {
      const float l = lightness[begin + i];
      const float sharp = std::clamp(l + amount * (l - blurred[begin + i]), 0.0f, 100.0f);
      shift[i] = (sharp - l) / 116.0f;
    }
    FromLabF(&fx[begin], &fy[begin], &fz[begin], shift, count, m, rgb);
    put(begin, count, rgb);
  }
}

}  // namespace

Image UnsharpMask(const Image& srgb, const UnsharpOptions& options) {
  Image out(srgb.width, srgb.height, 3);
  Sharpen(srgb, options, [&](size_t begin, size_t count, const float(*rgb)[kBlock]) {
    for (size_t i = 0; i < count; ++i)
      for (int c = 0; c < 3; ++c)
        out.pixels[3 * (begin + i) + c] = rgb[c][i];
  });
  return out;
}

std::vector<uint8_t> UnsharpLuma(const Image& srgb, const UnsharpOptions& options) {
  std::vector<uint8_t> luma(srgb.PixelCount());
  Sharpen(srgb, options, [&](size_t begin, size_t count, const float(*rgb)[kBlock]) {
    for (size_t i = 0; i < count; ++i) {
      const float pixel[3] = {rgb[0][i], rgb[1][i], rgb[2][i]};
      luma[begin + i] = LumaCode(pixel);
    }
  });
  return luma;
}

}  // namespace codedvo::odometry
