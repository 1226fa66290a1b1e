#include "optics/coded_image_direct.h"

#include <algorithm>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"

namespace codedvo::optics {
namespace {

// Per layer, an integral image of "mask non-zero" over the padded image, to test in O(1)
// whether a layer's mask is zero over a kernel window.
class NonZeroCounts {
 public:
  NonZeroCounts(const LayerScene& scene, int radius, BorderMode border)
      : w_(scene.width() + 2 * radius), h_(scene.height() + 2 * radius), radius_(radius) {
    counts_.assign(static_cast<size_t>(scene.layer_count()) * (w_ + 1) * (h_ + 1), 0);
    for (int k = 0; k < scene.layer_count(); ++k) {
      int* table = counts_.data() + static_cast<size_t>(k) * (w_ + 1) * (h_ + 1);
      for (int y = 0; y < h_; ++y) {
        const int sy = BorderSource(y - radius, scene.height(), border);
        for (int x = 0; x < w_; ++x) {
          const int sx = BorderSource(x - radius, scene.width(), border);
          const bool nz = sx >= 0 && sy >= 0 &&
                          scene.Mask(k, static_cast<size_t>(sy) * scene.width() + sx) != 0;
          table[(y + 1) * (w_ + 1) + x + 1] = nz + table[y * (w_ + 1) + x + 1] +
                                              table[(y + 1) * (w_ + 1) + x] -
                                              table[y * (w_ + 1) + x];
        }
      }
    }
  }
  // True if layer k has a non-zero mask within radius of image pixel (x, y).
  bool Any(int k, int x, int y) const {
    const int* table = counts_.data() + static_cast<size_t>(k) * (w_ + 1) * (h_ + 1);
    // Padded window [x, x + 2r] x [y, y + 2r].
    const int x1 = x + 2 * radius_ + 1, y1 = y + 2 * radius_ + 1;
    return table[y1 * (w_ + 1) + x1] - table[y * (w_ + 1) + x1] - table[y1 * (w_ + 1) + x] +
               table[y * (w_ + 1) + x] >
           0;
  }

 private:
  int w_, h_, radius_;
  std::vector<int> counts_;
};

}  // namespace

Image SimulateDirect(const PsfBank& bank, const LayerScene& scene, const CodedImageOptions& options,
                     const PixelRegion& region_in, int num_threads) {
  bank.Check("PSF bank");
  Ensure(scene.layer_count() == bank.DepthCount(), "direct: layer count differs from the bank");
  PixelRegion region = region_in;
  if (region.width == 0 && region.height == 0) region = {0, 0, scene.width(), scene.height()};
  Ensure(region.x0 >= 0 && region.y0 >= 0 && region.width > 0 && region.height > 0 &&
             region.x0 + region.width <= scene.width() &&
             region.y0 + region.height <= scene.height(),
         "direct: region outside the image");
  const int width = scene.width(), height = scene.height(), layers = scene.layer_count();
  const int kernel = bank.kernel_size, r = kernel / 2;
  const BorderMode border = options.border;
  const bool layered = options.model == CodingModel::kLayered;
  const Image composite = layered ? Image() : scene.Composite();
  // C_k = sum_{k' >= k} M_k' (layer index grows with depth: "not nearer than k").
  std::vector<float> cumulative;
  if (layered) {
    cumulative.assign(static_cast<size_t>(layers) * scene.PixelCount(), 0.0f);
    for (int k = layers - 1; k >= 0; --k) {
      for (size_t p = 0; p < scene.PixelCount(); ++p) {
        const float farther =
            k + 1 < layers ? cumulative[static_cast<size_t>(k + 1) * scene.PixelCount() + p] : 0;
        cumulative[static_cast<size_t>(k) * scene.PixelCount() + p] = farther + scene.Mask(k, p);
      }
    }
  }
  const NonZeroCounts nonzero(scene, r, border);
  Image out(region.width, region.height, 3, 0.0f);
  ParallelFor(region.height, num_threads, [&](int oy, int) {
    const int y = region.y0 + oy;
    for (int ox = 0; ox < region.width; ++ox) {
      const int x = region.x0 + ox;
      const size_t p = static_cast<size_t>(y) * width + x;
      for (int c = 0; c < 3; ++c) {
        double s = 0;
        for (int k = layers - 1; k >= 0; --k) {
          if (!layered && scene.Mask(k, p) == 0) continue;
          if (layered && !nonzero.Any(k, x, y)) continue;
          double a = 0, b = 0, e = 0;
          for (int row = 0; row < kernel; ++row) {
            const int sy = BorderSource(y - (row - r), height, border);
            if (sy < 0) continue;
            for (int col = 0; col < kernel; ++col) {
              const int sx = BorderSource(x - (col - r), width, border);
              if (sx < 0) continue;
              const double h = bank.At(k, row, col, c);
              const size_t q = static_cast<size_t>(sy) * width + sx;
              if (!layered) {
                a += h * composite.pixels[q * 3 + c];
                continue;
              }
              a += h * scene.Contribution(k, q, c);
              b += h * scene.Mask(k, q);
              e += h * cumulative[static_cast<size_t>(k) * scene.PixelCount() + q];
            }
          }
          if (!layered) {
            s += scene.Mask(k, p) * a;
            continue;
          }
          const double floor = kEnergyFloor * std::abs(bank.Sum(k, c));
          if (!(e > floor)) continue;
          s = std::max(a, 0.0) / e + (1.0 - std::clamp(b / e, 0.0, 1.0)) * s;
        }
        out.At(ox, oy, c) = static_cast<float>(s);
      }
    }
  });
  return out;
}

}  // namespace codedvo::optics
