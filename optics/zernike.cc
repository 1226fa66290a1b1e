// Zernike phase masks: analytic Noll polynomials (Noll 1976) and PhaseCam3D's sampled basis
// with its height-map rule h = relu(u2 a + lambda_ref) (PhaseCam3D depth_estimation.py).
#include "optics/zernike.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace codedvo::optics {
namespace {

double Factorial(int k) {
  return std::tgamma(k + 1.0);
}

// R_n^m(rho), m >= 0 and n - m even.
double RadialPolynomial(int n, int m, double rho) {
  double sum = 0;
  for (int s = 0; s <= (n - m) / 2; ++s) {
    const double c = (s % 2 ? -1.0 : 1.0) * Factorial(n - s) /
                     (Factorial(s) * Factorial((n + m) / 2 - s) * Factorial((n - m) / 2 - s));
    sum += c * std::pow(rho, n - 2 * s);
  }
  return sum;
}

}  // namespace

NollMode NollModeOf(int j) {
  Ensure(j >= 1, "Noll index must be >= 1, got " + std::to_string(j));
  // Walk the radial orders: order n holds n + 1 indices.
  NollMode mode;
  int rest = j - 1;
  while (rest > mode.n) {
    ++mode.n;
    rest -= mode.n;
  }
  // Within order n, m runs over n%2, n%2+2, ... with each m > 0 appearing twice (even j: cos).
  mode.m = mode.n % 2 + 2 * ((rest + (mode.n + 1) % 2) / 2);
  mode.sine = mode.m != 0 && j % 2 == 1;
  return mode;
}

double NollZernike(int j, double rho, double theta) {
  const NollMode mode = NollModeOf(j);
  const double radial = RadialPolynomial(mode.n, mode.m, rho);
  if (mode.m == 0) return std::sqrt(mode.n + 1.0) * radial;
  const double angular = mode.sine ? std::sin(mode.m * theta) : std::cos(mode.m * theta);
  return std::sqrt(2.0 * (mode.n + 1.0)) * radial * angular;
}

PupilMap HeightMapFromNoll(const std::vector<double>& coefficients_m, int pupil_samples,
                           double pupil_extent) {
  const std::vector<double> x = PupilCoordinates(pupil_samples, pupil_extent);
  PupilMap map = FlatHeightMap(pupil_samples);
  for (int row = 0; row < pupil_samples; ++row) {
    for (int column = 0; column < pupil_samples; ++column) {
      const double rho = std::hypot(x[column], x[row]);
      if (rho > 1.0 + 1e-9) continue;
      const double theta = std::atan2(x[row], x[column]);
      double h = 0;
      for (size_t i = 0; i < coefficients_m.size(); ++i) {
        if (coefficients_m[i] != 0)
          h += coefficients_m[i] * NollZernike(static_cast<int>(i) + 1, std::min(rho, 1.0), theta);
      }
      map.values[static_cast<size_t>(row) * pupil_samples + column] = h;
    }
  }
  map.provenance = {{"source", "zernike_noll"}, {"coefficients_m", coefficients_m}};
  return map;
}

ZernikeBasis ReadZernikeBasis(const std::filesystem::path& path, int pupil_samples) {
  const TextMatrix matrix = ReadTextMatrix(path);
  const int pixels = pupil_samples * pupil_samples;
  if (matrix.rows != pixels) {
    ThrowFileError(path, "Zernike basis has " + std::to_string(matrix.rows) + " rows, expected " +
                             std::to_string(pixels) + " (pupil_samples^2)");
  }
  ZernikeBasis basis;
  basis.size = pupil_samples;
  basis.modes = matrix.columns;
  basis.values = matrix.values;
  basis.file = path;
  return basis;
}

PupilMap HeightMapFromPhaseCam3D(const std::vector<double>& coefficients_m,
                                 const ZernikeBasis& basis, double offset_m) {
  if (static_cast<int>(coefficients_m.size()) > basis.modes) {
    ThrowFileError(basis.file, "Zernike basis has " + std::to_string(basis.modes) + " modes but " +
                                   std::to_string(coefficients_m.size()) +
                                   " coefficients were given");
  }
  PupilMap map = FlatHeightMap(basis.size);
  for (size_t pixel = 0; pixel < map.values.size(); ++pixel) {
    double g = offset_m;
    for (size_t m = 0; m < coefficients_m.size(); ++m) {
      g += basis.values[pixel * basis.modes + m] * coefficients_m[m];
    }
    map.values[pixel] = std::max(g, 0.0);
  }
  map.provenance = {{"source", "zernike_phasecam3d"},
                    {"basis_file", basis.file.string()},
                    {"offset_m", offset_m},
                    {"coefficients_m", coefficients_m}};
  return map;
}

std::vector<double> ReadZernikeCoefficients(const std::filesystem::path& path) {
  const TextMatrix matrix = ReadTextMatrix(path);
  if (matrix.columns != 1) {
    ThrowFileError(path, "expected one Zernike coefficient per line, found " +
                             std::to_string(matrix.columns) + " per line");
  }
  return matrix.values;
}

}  // namespace codedvo::optics
