#include "core/synthetic_rgbd.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"

namespace codedvo {
namespace {

// Integer hash (splitmix64 finaliser) for lattice noise.
uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

double Lattice(uint64_t seed, int64_t i, int64_t j) {
  const uint64_t h =
      Mix(seed ^ Mix(static_cast<uint64_t>(i) * 0x632be59bd9b4e019ull ^ static_cast<uint64_t>(j)));
  return (h >> 11) * (1.0 / 9007199254740992.0);
}

// Bilinear value noise in [0, 1] at (u, v) in lattice units.
double ValueNoise(uint64_t seed, double u, double v) {
  const double fu = std::floor(u), fv = std::floor(v);
  const int64_t i = static_cast<int64_t>(fu), j = static_cast<int64_t>(fv);
  const double a = u - fu, b = v - fv;
  const double sa = a * a * (3 - 2 * a), sb = b * b * (3 - 2 * b);
  const double top = Lattice(seed, i, j) * (1 - sa) + Lattice(seed, i + 1, j) * sa;
  const double bottom = Lattice(seed, i, j + 1) * (1 - sa) + Lattice(seed, i + 1, j + 1) * sa;
  return top * (1 - sb) + bottom * sb;
}

// A texture for one surface: base colour modulated by checkers, stripes and two octaves of noise.
std::array<float, 3> Texture(uint64_t seed, int surface, double u, double v) {
  static constexpr std::array<std::array<double, 3>, 4> kBase = {
      {{0.55, 0.45, 0.35}, {0.25, 0.45, 0.65}, {0.75, 0.30, 0.25}, {0.40, 0.55, 0.30}}};
  const uint64_t s = seed * 4 + static_cast<uint64_t>(surface);
  const double checker =
      ((static_cast<int64_t>(std::floor(u / 24)) + static_cast<int64_t>(std::floor(v / 24))) & 1)
          ? 1.0
          : 0.55;
  const double stripes = 0.8 + 0.2 * std::sin(u * 0.45 + 3 * ValueNoise(s, u / 40, v / 40));
  const double noise = 0.6 * ValueNoise(s + 11, u / 6, v / 6) + 0.4 * ValueNoise(s + 23, u, v);
  const double shade = checker * stripes * (0.55 + 0.45 * noise);
  std::array<float, 3> rgb{};
  for (int c = 0; c < 3; ++c)
    rgb[c] = static_cast<float>(std::clamp(kBase[surface][c] * shade, 0.0, 1.0));
  return rgb;
}

}  // namespace

void SyntheticRgbdOptions::Check() const {
  Ensure(width >= 8 && height >= 8, "synthetic frame: width and height must be >= 8");
  Ensure(near_depth_m > 0 && near_depth_m < mid_depth_m && mid_depth_m < far_depth_m,
         "synthetic frame: need 0 < near_depth_m < mid_depth_m < far_depth_m");
}

RgbdFrame MakeSyntheticRgbd(const SyntheticRgbdOptions& options) {
  options.Check();
  const int w = options.width, h = options.height;
  RgbdFrame frame{Image(w, h, 3), Image(w, h, 1)};
  // Planes as rectangles in normalised image coordinates; later ones occlude earlier ones.
  const double mid_x0 = 0.12 * w, mid_x1 = 0.62 * w, mid_y0 = 0.15 * h, mid_y1 = 0.75 * h;
  const double near_x0 = 0.50 * w, near_x1 = 0.85 * w, near_y0 = 0.40 * h, near_y1 = 0.92 * h;
  const double floor_y0 = 0.80 * h;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      int surface = 0;
      double depth = options.far_depth_m;
      if (options.slanted_floor && y >= floor_y0) {
        // Floor: depth falls from 1.5x the far wall at floor_y0 to the near depth at the bottom.
        const double t = (y - floor_y0) / std::max(1.0, h - 1 - floor_y0);
        const double inv = (1 - t) / (1.5 * options.far_depth_m) + t / options.near_depth_m;
        depth = 1.0 / inv;
        surface = 3;
      }
      if (x >= mid_x0 && x < mid_x1 && y >= mid_y0 && y < mid_y1) {
        surface = 1;
        depth = options.mid_depth_m;
      }
      if (x >= near_x0 && x < near_x1 && y >= near_y0 && y < near_y1) {
        surface = 2;
        depth = options.near_depth_m;
      }
      const auto rgb = Texture(options.seed, surface, x, y);
      for (int c = 0; c < 3; ++c)
        frame.rgb_linear.At(x, y, c) = rgb[c];
      frame.depth_m.At(x, y) = static_cast<float>(depth);
    }
  }
  return frame;
}

}  // namespace codedvo
