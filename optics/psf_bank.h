// A PSF bank: one RGB point-spread function per depth sample, depth-major (D, K, K, 3), channel
// order R, G, B, K odd, row-major kernels (row = image y, column = image x). depths_m travels
// with it. The image formation model is a true convolution with these kernels.
#pragma once

#include <array>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace codedvo::optics {

struct PsfBank {
  std::vector<double> depths_m;  // D depth samples in metres, strictly increasing.
  int kernel_size = 0;           // K (odd).
  std::vector<float> values;     // D * K * K * 3 values, (depth, row, column, channel).
  std::array<double, 3> wavelengths_m = {610e-9, 530e-9, 470e-9};  // Of channels R, G, B.
  nlohmann::json parameters = nlohmann::json::object();  // Provenance (optics, mask), if known.

  int DepthCount() const { return static_cast<int>(depths_m.size()); }
  // Value of kernel `depth` at (row, column) for channel c.
  float At(int depth, int row, int column, int c) const {
    return values[((static_cast<size_t>(depth) * kernel_size + row) * kernel_size + column) * 3 +
                  c];
  }
  // Sum of kernel `depth`, channel c.
  double Sum(int depth, int c) const;
  // Throws codedvo::Error (prefixed by context) unless: D >= 1, depths finite, positive and
  // strictly increasing, K odd and >= 1, values.size() == D*K*K*3, every value finite.
  void Check(const std::string& context) const;
};

}  // namespace codedvo::optics
