// Unsharp masking of CIELAB L*; see unsharp_mask.h.
#include "odometry/unsharp_mask.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/srgb.h"

namespace codedvo::odometry {
namespace {

// sRGB primaries, D65 white (IEC 61966-2-1): linear RGB -> XYZ and back.
constexpr double kRgbToXyz[3][3] = {{0.4124564, 0.3575761, 0.1804375},
                                    {0.2126729, 0.7151522, 0.0721750},
                                    {0.0193339, 0.1191920, 0.9503041}};
constexpr double kXyzToRgb[3][3] = {{3.2404542, -1.5371385, -0.4985314},
                                    {-0.9692660, 1.8760108, 0.0415560},
                                    {0.0556434, -0.2040259, 1.0572252}};
constexpr double kWhite[3] = {0.95047, 1.0, 1.08883};                  // D65, Y = 1.
constexpr double kEpsilon = 216.0 / 24389.0, kKappa = 24389.0 / 27.0;  // CIE 15:2004.

double LabF(double t) {
  return t > kEpsilon ? std::cbrt(t) : (kKappa * t + 16.0) / 116.0;
}
double LabFInverse(double f) {
  const double t = f * f * f;
  return t > kEpsilon ? t : (116.0 * f - 16.0) / kKappa;
}

struct Lab {
  double l, a, b;
};

Lab ToLab(const float* srgb) {
  double lin[3], xyz[3];
  for (int c = 0; c < 3; ++c)
    lin[c] = SrgbToLinear(std::clamp(srgb[c], 0.0f, 1.0f));
  for (int r = 0; r < 3; ++r)
    xyz[r] = (kRgbToXyz[r][0] * lin[0] + kRgbToXyz[r][1] * lin[1] + kRgbToXyz[r][2] * lin[2]) /
             kWhite[r];
  const double fx = LabF(xyz[0]), fy = LabF(xyz[1]), fz = LabF(xyz[2]);
  return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

void FromLab(const Lab& lab, float* srgb) {
  const double fy = (lab.l + 16.0) / 116.0;
  const double xyz[3] = {LabFInverse(fy + lab.a / 500.0) * kWhite[0], LabFInverse(fy) * kWhite[1],
                         LabFInverse(fy - lab.b / 200.0) * kWhite[2]};
  for (int r = 0; r < 3; ++r) {
    const double lin =
        kXyzToRgb[r][0] * xyz[0] + kXyzToRgb[r][1] * xyz[1] + kXyzToRgb[r][2] * xyz[2];
    srgb[r] = LinearToSrgb(static_cast<float>(std::clamp(lin, 0.0, 1.0)));
  }
}

// fspecial('gaussian', 2 ceil(2 sigma) + 1, sigma) is the outer product of this kernel.
std::vector<double> GaussianKernel(double sigma) {
  const int half = static_cast<int>(std::ceil(2.0 * sigma));
  std::vector<double> k(2 * half + 1);
  double sum = 0.0;
  for (int i = -half; i <= half; ++i)
    sum += k[i + half] = std::exp(-0.5 * i * i / (sigma * sigma));
  for (double& v : k)
    v /= sum;
  return k;
}

// One separable pass along x (step 1) or y (step width) with replicated borders.
std::vector<double> Blur1D(const std::vector<double>& in, int width, int height,
                           const std::vector<double>& k, bool along_x) {
  const int half = static_cast<int>(k.size() / 2);
  std::vector<double> out(in.size());
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      double s = 0.0;
      for (int i = -half; i <= half; ++i) {
        const int xs = along_x ? std::clamp(x + i, 0, width - 1) : x;
        const int ys = along_x ? y : std::clamp(y + i, 0, height - 1);
        s += k[i + half] * in[static_cast<size_t>(ys) * width + xs];
      }
      out[static_cast<size_t>(y) * width + x] = s;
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

double SrgbToLightness(double r, double g, double b) {
  const float c[3] = {static_cast<float>(r), static_cast<float>(g), static_cast<float>(b)};
  return ToLab(c).l;
}

Image UnsharpMask(const Image& srgb, const UnsharpOptions& options) {
  options.Check();
  Ensure(srgb.channels == 3, "unsharp: expected a 3-channel sRGB image, got " +
                                 std::to_string(srgb.channels) + " channels");
  const size_t n = srgb.PixelCount();
  std::vector<Lab> lab(n);
  std::vector<double> lightness(n);
  for (size_t p = 0; p < n; ++p) {
    lab[p] = ToLab(&srgb.pixels[3 * p]);
    lightness[p] = lab[p].l;
  }
  const std::vector<double> k = GaussianKernel(options.radius);
  const std::vector<double> blurred = Blur1D(Blur1D(lightness, srgb.width, srgb.height, k, true),
                                             srgb.width, srgb.height, k, false);
  Image out(srgb.width, srgb.height, 3);
  for (size_t p = 0; p < n; ++p) {
    Lab sharp = lab[p];
    sharp.l = std::clamp(lightness[p] + options.amount * (lightness[p] - blurred[p]), 0.0, 100.0);
    FromLab(sharp, &out.pixels[3 * p]);
  }
  return out;
}

}  // namespace codedvo::odometry
