// Helpers for the coded-image tests: small synthetic PSF banks, textures and scenes.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/deep_layers.h"
#include "core/image.h"
#include "optics/layer_scene.h"
#include "optics/psf_bank.h"

namespace codedvo::testing {

// A bank with depths_m and kernel(k, row, col, c) as values.
inline optics::PsfBank MakeBank(const std::vector<double>& depths_m, int kernel_size,
                                const std::function<double(int, int, int, int)>& kernel) {
  optics::PsfBank bank;
  bank.depths_m = depths_m;
  bank.kernel_size = kernel_size;
  bank.values.resize(depths_m.size() * kernel_size * kernel_size * 3);
  for (int k = 0; k < static_cast<int>(depths_m.size()); ++k)
    for (int row = 0; row < kernel_size; ++row)
      for (int col = 0; col < kernel_size; ++col)
        for (int c = 0; c < 3; ++c)
          bank.values[((static_cast<size_t>(k) * kernel_size + row) * kernel_size + col) * 3 + c] =
              static_cast<float>(kernel(k, row, col, c));
  return bank;
}

// Strictly positive, not 180-degree symmetric, different per layer and channel: an off-centre
// anisotropic Gaussian plus a small floor, with sums below 1 that differ per (k, c).
inline optics::PsfBank AsymmetricBank(int layers, int kernel_size) {
  std::vector<double> depths;
  for (int k = 0; k < layers; ++k)
    depths.push_back(0.5 * std::pow(2.0, k));
  const int r = kernel_size / 2;
  return MakeBank(depths, kernel_size, [=](int k, int row, int col, int c) {
    const double sx = 0.6 + 0.5 * k + 0.1 * c, sy = 0.4 + 0.35 * k;
    const double dx = col - r - 0.7 - 0.2 * c, dy = row - r + 0.4 * (k % 2 ? 1 : -1);
    const double g = std::exp(-0.5 * (dx * dx / (sx * sx) + dy * dy / (sy * sy)));
    return (0.8 - 0.05 * c - 0.3 * k / layers) * (g + 0.01) / (2 * M_PI * sx * sy + 0.01 * 49);
  });
}

// Deterministic texture in [0.05, 0.95].
inline Image Texture(int width, int height, uint64_t seed) {
  Image image(width, height, 3);
  uint64_t state = seed * 0x9e3779b97f4a7c15ull + 1;
  for (float& v : image.pixels) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    v = 0.05f + 0.9f * static_cast<float>((state >> 40) & 0xffff) / 65535.0f;
  }
  return image;
}

// Direct true convolution of channel c of image with kernel k of bank at interior pixel (x, y).
inline double ConvolveAt(const optics::PsfBank& bank, int k, const Image& image, int x, int y,
                         int c) {
  const int r = bank.kernel_size / 2;
  double sum = 0;
  for (int row = 0; row < bank.kernel_size; ++row)
    for (int col = 0; col < bank.kernel_size; ++col)
      sum += bank.At(k, row, col, c) * image.At(x - (col - r), y - (row - r), c);
  return sum;
}

// A labelled scene with the given per-pixel labels.
inline optics::LayerScene LabelScene(const Image& rgb, const std::function<int(int, int)>& label,
                                     int layers) {
  std::vector<uint16_t> labels(rgb.PixelCount());
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x)
      labels[static_cast<size_t>(y) * rgb.width + x] = static_cast<uint16_t>(label(x, y));
  return optics::LayerScene::FromLabels(rgb, labels, layers);
}

// Largest absolute difference of two same-size images.
inline double MaxAbsDiff(const Image& a, const Image& b) {
  double m = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    m = std::max(m, static_cast<double>(std::fabs(a.pixels[i] - b.pixels[i])));
  return m;
}

// Deep layers (core/deep_layers.h) of a width x height frame whose pixel (x, y) covers the share
// share(x, y, k) of itself with layer k (shares of a pixel sum to 1) at radiance
// radiance(x, y, k, c): OpenEXR's convention, A = share / (what nearer samples leave) and colour
// premultiplied by A.
inline DeepLayers DeepFromShares(int width, int height, const std::vector<double>& depths_m,
                                 int guard_px, const std::function<float(int, int, int)>& share,
                                 const std::function<float(int, int, int, int)>& radiance) {
  DeepLayers l;
  l.width = width;
  l.height = height;
  l.layer_depths_m = depths_m;
  l.guard_px = guard_px;
  l.sample_offsets = {0};
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      float remaining = 1.0f;
      for (int k = 0; k < static_cast<int>(depths_m.size()); ++k) {
        const float m = share(x, y, k);
        if (m <= 0.0f) continue;
        const float a = std::min(1.0f, m / remaining);
        l.layer.push_back(static_cast<uint32_t>(k));
        l.depth_m.push_back(static_cast<float>(depths_m[k]));
        l.alpha.push_back(a);
        for (int c = 0; c < 3; ++c)
          l.rgb.push_back(a * radiance(x, y, k, c));
        remaining -= m;
      }
      l.sample_offsets.push_back(static_cast<uint32_t>(l.layer.size()));
    }
  }
  return l;
}

// The dense layer-major stack (optics::LayerScene::FromLayers) of deep layers, flattened front
// to back with "over" here, independently of the library's conversion.
inline optics::LayerScene DenseSceneOf(const DeepLayers& l) {
  const size_t pixels = l.PixelCount(), layers = l.layer_depths_m.size();
  std::vector<float> coverage(layers * pixels, 0.0f), radiance(layers * pixels * 3, 0.0f);
  for (size_t p = 0; p < pixels; ++p) {
    double t = 1.0;
    for (uint32_t s = l.sample_offsets[p]; s < l.sample_offsets[p + 1]; ++s) {
      const size_t i = l.layer[s] * pixels + p;
      coverage[i] = static_cast<float>(t * l.alpha[s]);
      for (int c = 0; c < 3; ++c)  // Mean radiance: C / A.
        radiance[i * 3 + c] = l.rgb[3 * s + c] / l.alpha[s];
      t *= 1.0 - l.alpha[s];
    }
  }
  return optics::LayerScene::FromLayers(l.width, l.height, static_cast<int>(layers),
                                        std::move(coverage), std::move(radiance));
}

}  // namespace codedvo::testing
