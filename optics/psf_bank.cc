#include "optics/psf_bank.h"

#include <cmath>

#include "core/error.h"

namespace codedvo::optics {

double PsfBank::Sum(int depth, int c) const {
  double sum = 0;
  for (int r = 0; r < kernel_size; ++r) {
    for (int col = 0; col < kernel_size; ++col)
      sum += At(depth, r, col, c);
  }
  return sum;
}

void PsfBank::Check(const std::string& context) const {
  Ensure(!depths_m.empty(), context + ": PSF bank has no depth layers");
  for (size_t i = 0; i < depths_m.size(); ++i) {
    Ensure(std::isfinite(depths_m[i]) && depths_m[i] > 0,
           context + ": PSF bank depth " + std::to_string(i) + " is not a positive number");
    Ensure(i == 0 || depths_m[i] > depths_m[i - 1],
           context + ": PSF bank depths must be strictly increasing");
  }
  Ensure(
      kernel_size >= 1 && kernel_size % 2 == 1,
      context + ": PSF kernels must be odd and square, found size " + std::to_string(kernel_size));
  const size_t expected = depths_m.size() * kernel_size * kernel_size * 3;
  Ensure(values.size() == expected, context + ": PSF bank has " + std::to_string(values.size()) +
                                        " values, expected " + std::to_string(expected));
  for (size_t i = 0; i < values.size(); ++i) {  // The message only on failure.
    if (!std::isfinite(values[i]))
      throw Error(context + ": PSF bank value " + std::to_string(i) + " is not finite");
  }
}

}  // namespace codedvo::optics
