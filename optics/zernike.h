// Phase masks from Zernike coefficients, two ways:
//  - Noll-indexed Zernike polynomials (Noll 1976, J. Opt. Soc. Am. 66(3), eq. 3 and Table I),
//    computed analytically on the unit disc of the pupil grid:
//      Z_j = sqrt(n+1) R_n^0(r)                         (m = 0)
//      Z_j = sqrt(2(n+1)) R_n^m(r) cos(m theta)         (m != 0, j even)
//      Z_j = sqrt(2(n+1)) R_n^m(r) sin(m theta)         (m != 0, j odd)
//    with R_n^m(r) = sum_s (-1)^s (n-s)! / (s! ((n+m)/2-s)! ((n-m)/2-s)!) r^(n-2s), normalised
//    so that (1/pi) * integral over the unit disc of Z_j Z_k = delta_jk. theta = atan2(y, x),
//    x = pupil column coordinate, y = pupil row coordinate (rows increase downwards).
//    Height h(x, y) = sum_j a_j Z_j(x, y) metres inside r <= 1, 0 outside; a_j in metres.
//  - PhaseCam3D's basis u2 (zernike_basis.mat, shared as zernike_basis_u2.txt: 529 x 55, column
//    m = mode m on the 23 x 23 grid, row-major, zero outside the aperture). PhaseCam3D
//    (depth_estimation.py, Wu et al. 2019) forms the height map as
//      h = relu(u2 a + lambda_ref),  a_m in metres (clipped to +-lambda_ref/2 in training),
//    the lambda_ref = 530 nm offset keeping the height positive; we do exactly the same, so
//    PhaseCam3D's a_zernike.txt reproduces its HeightMap.txt.
#pragma once

#include <filesystem>
#include <vector>

#include "core/enum_names.h"
#include "optics/phase_mask.h"

namespace codedvo::optics {

// Which of the two bases above a coefficient file refers to.
enum class ZernikeBasisKind { kNoll, kPhaseCam3D };

// The bases' names (flags and run records).
inline constexpr EnumEntry<ZernikeBasisKind> kZernikeBasisNames[] = {
    {ZernikeBasisKind::kNoll, "noll"}, {ZernikeBasisKind::kPhaseCam3D, "phasecam3d"}};

// Radial order n, azimuthal frequency m >= 0 and parity of Noll index j >= 1.
struct NollMode {
  int n = 0;
  int m = 0;
  bool sine = false;  // sin(m theta) term (odd j with m != 0); cos otherwise.
};

// The (n, m) of Noll index j (j >= 1). Throws codedvo::Error for j < 1.
NollMode NollModeOf(int j);

// Noll-normalised Zernike polynomial Z_j at polar pupil coordinates (rho in [0, 1], theta).
double NollZernike(int j, double rho, double theta);

// h = sum_i coefficients_m[i] * Z_{i+1} (Noll j = i + 1, so the first coefficient is piston) on
// the pupil grid, inside the unit disc (r <= 1 + 1e-9); 0 outside. Metres.
PupilMap HeightMapFromNoll(const std::vector<double>& coefficients_m, int pupil_samples,
                           double pupil_extent);

// A sampled Zernike basis: column m is mode m on the pupil grid (row-major).
struct ZernikeBasis {
  int size = 0;                // Pupil samples per side, N.
  int modes = 0;               // Columns.
  std::vector<double> values;  // (N * N) x modes, row-major: values[pixel * modes + mode].
  std::filesystem::path file;  // Where it was read from.
};

// Reads a basis text file with pupil_samples^2 rows. Throws naming the file for a wrong row
// count or bad numbers.
ZernikeBasis ReadZernikeBasis(const std::filesystem::path& path, int pupil_samples);

// PhaseCam3D's height map: h = max(0, basis * coefficients_m + offset_m), metres; PhaseCam3D
// uses offset_m = lambda_ref = 530 nm. Coefficients beyond the count given are zero. Throws if
// more coefficients than basis modes are given.
PupilMap HeightMapFromPhaseCam3D(const std::vector<double>& coefficients_m,
                                 const ZernikeBasis& basis, double offset_m);

// Reads Zernike coefficients (metres), one number per line ('#' comments allowed). Throws
// naming the file and line on bad input, or if a line has more than one number.
std::vector<double> ReadZernikeCoefficients(const std::filesystem::path& path);

}  // namespace codedvo::optics
