// Area resampling of PSF kernels to a coarser pixel pitch; see psf_resample.h.
#include "optics/psf_resample.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"

namespace codedvo::optics {
namespace {

// w_k(i) of the header as a K' x K matrix, row k: the length of new pixel k's span inside old
// pixel i.
std::vector<double> OverlapWeights(int old_size, int new_size, double ratio) {
  std::vector<double> w(static_cast<size_t>(new_size) * old_size, 0.0);
  for (int k = 0; k < new_size; ++k) {
    const double lo = (k - new_size / 2.0) * ratio + old_size / 2.0;
    const double hi = lo + ratio;
    for (int i = 0; i < old_size; ++i)
      w[static_cast<size_t>(k) * old_size + i] =
          std::max(0.0, std::min(hi, i + 1.0) - std::max(lo, 1.0 * i));
  }
  return w;
}

}  // namespace

int ResampledKernelSize(int kernel_size, double pitch_ratio) {
  // The tolerance keeps K / s for exact divisors (23 / 1 = 23) from rounding up a size.
  int size = static_cast<int>(std::ceil(kernel_size / pitch_ratio - 1e-9));
  return size % 2 == 1 ? size : size + 1;
}

PsfBank ResamplePsfBank(const PsfBank& bank, double pitch_ratio) {
  const int k_old = bank.kernel_size;
  Ensure(std::isfinite(pitch_ratio) && pitch_ratio >= 1.0 && pitch_ratio <= k_old,
         "PSF resampling: pixel pitch ratio " + std::to_string(pitch_ratio) + " must be in [1, " +
             std::to_string(k_old) + "] (the kernel side)");
  if (pitch_ratio == 1.0) return bank;
  const int k_new = ResampledKernelSize(k_old, pitch_ratio);
  const std::vector<double> w = OverlapWeights(k_old, k_new, pitch_ratio);
  PsfBank out = bank;
  out.kernel_size = k_new;
  out.values.assign(static_cast<size_t>(bank.DepthCount()) * k_new * k_new * 3, 0.0f);
  std::vector<double> rows(static_cast<size_t>(k_new) * k_old);  // sum_i w_k(i) h(i, j).
  for (int d = 0; d < bank.DepthCount(); ++d) {
    for (int c = 0; c < 3; ++c) {
      std::fill(rows.begin(), rows.end(), 0.0);
      for (int k = 0; k < k_new; ++k)
        for (int i = 0; i < k_old; ++i)
          for (int j = 0; j < k_old; ++j)
            rows[static_cast<size_t>(k) * k_old + j] +=
                w[static_cast<size_t>(k) * k_old + i] * bank.At(d, i, j, c);
      for (int k = 0; k < k_new; ++k) {
        for (int l = 0; l < k_new; ++l) {
          double sum = 0.0;
          for (int j = 0; j < k_old; ++j)
            sum += rows[static_cast<size_t>(k) * k_old + j] * w[static_cast<size_t>(l) * k_old + j];
          out.values[((static_cast<size_t>(d) * k_new + k) * k_new + l) * 3 + c] =
              static_cast<float>(sum);
        }
      }
    }
  }
  out.parameters["pixel_pitch_ratio"] = pitch_ratio;
  return out;
}

}  // namespace codedvo::optics
