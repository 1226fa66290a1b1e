// NumPy .npy files (format 1.0/2.0/3.0): little-endian float32 arrays in C order, the format of
// CodedVO's PSF bank and of NumPy image dumps.
#pragma once

#include <cstddef>
#include <filesystem>
#include <vector>

namespace codedvo {

struct NpyArray {
  std::vector<size_t> shape;  // Dimensions, outermost first (C order).
  std::vector<float> values;  // Product of shape values, C order.
};

// Reads a float32 (or float64, converted) little-endian C-order array. Throws naming the file
// for a bad magic string, a malformed header, another dtype, Fortran order, or a short file.
NpyArray ReadNpy(const std::filesystem::path& path);

// Writes values as '<f4' with the given shape, atomically. shape's product must equal
// values.size().
void WriteNpy(const std::filesystem::path& path, const std::vector<size_t>& shape,
              const std::vector<float>& values);

}  // namespace codedvo
