// Zernike masks: Noll ordering and normalisation, orthonormality on the disc, PhaseCam3D's basis
// and height-map rule, and the Noll Z4 mask acting exactly as defocus.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "optics/psf.h"
#include "optics/zernike.h"
#include "tests/optics/optics_test_util.h"

namespace codedvo::optics {
namespace {

using testing::ReferencePath;

TEST(Noll, IndexToOrders) {
  // Noll 1976, Table I: j -> (n, m), odd j with m != 0 is the sine term.
  const int expected[][3] = {{1, 0, 0},  {2, 1, 1},  {3, 1, 1},  {4, 2, 0},  {5, 2, 2},  {6, 2, 2},
                             {7, 3, 1},  {8, 3, 1},  {9, 3, 3},  {10, 3, 3}, {11, 4, 0}, {12, 4, 2},
                             {13, 4, 2}, {14, 4, 4}, {15, 4, 4}, {16, 5, 1}, {22, 6, 0}};
  for (const auto& e : expected) {
    const NollMode mode = NollModeOf(e[0]);
    EXPECT_EQ(mode.n, e[1]) << "j = " << e[0];
    EXPECT_EQ(mode.m, e[2]) << "j = " << e[0];
    EXPECT_EQ(mode.sine, e[2] != 0 && e[0] % 2 == 1) << "j = " << e[0];
  }
  EXPECT_THROW(NollModeOf(0), Error);
}

TEST(Noll, LowOrderPolynomials) {
  for (double rho : {0.0, 0.3, 0.7, 1.0}) {
    for (double theta : {0.0, 0.4, 2.0, -1.3}) {
      EXPECT_NEAR(NollZernike(1, rho, theta), 1.0, 1e-12);
      EXPECT_NEAR(NollZernike(2, rho, theta), 2 * rho * std::cos(theta), 1e-12);
      EXPECT_NEAR(NollZernike(3, rho, theta), 2 * rho * std::sin(theta), 1e-12);
      EXPECT_NEAR(NollZernike(4, rho, theta), std::sqrt(3.0) * (2 * rho * rho - 1), 1e-12);
      EXPECT_NEAR(NollZernike(5, rho, theta), std::sqrt(6.0) * rho * rho * std::sin(2 * theta),
                  1e-12);
      EXPECT_NEAR(NollZernike(6, rho, theta), std::sqrt(6.0) * rho * rho * std::cos(2 * theta),
                  1e-12);
      EXPECT_NEAR(NollZernike(7, rho, theta),
                  std::sqrt(8.0) * (3 * std::pow(rho, 3) - 2 * rho) * std::sin(theta), 1e-12);
      EXPECT_NEAR(NollZernike(11, rho, theta),
                  std::sqrt(5.0) * (6 * std::pow(rho, 4) - 6 * rho * rho + 1), 1e-12);
    }
  }
}

TEST(Noll, OrthonormalOnTheUnitDisc) {
  // (1/pi) * integral over the disc of Z_j Z_k, by the midpoint rule on a fine grid.
  constexpr int kModes = 21;
  constexpr int kGrid = 200;
  std::vector<std::vector<double>> values(kModes + 1);
  double area = 0;
  for (int iy = 0; iy < kGrid; ++iy) {
    for (int ix = 0; ix < kGrid; ++ix) {
      const double x = -1 + (ix + 0.5) * 2.0 / kGrid, y = -1 + (iy + 0.5) * 2.0 / kGrid;
      const double rho = std::hypot(x, y);
      if (rho > 1) continue;
      area += 1;
      for (int j = 1; j <= kModes; ++j)
        values[j].push_back(NollZernike(j, rho, std::atan2(y, x)));
    }
  }
  for (int j = 1; j <= kModes; ++j) {
    for (int k = j; k <= kModes; ++k) {
      double inner = 0;
      for (size_t i = 0; i < values[j].size(); ++i)
        inner += values[j][i] * values[k][i];
      EXPECT_NEAR(inner / area, j == k ? 1.0 : 0.0, 5e-3) << "j = " << j << ", k = " << k;
    }
  }
}

TEST(Noll, HeightMapOnTheDisc) {
  const double a = 2e-7;
  const PupilMap map = HeightMapFromNoll({0, 0, 0, a}, 23, 1.1);
  const std::vector<double> x = PupilCoordinates(23, 1.1);
  for (int r = 0; r < 23; ++r) {
    for (int c = 0; c < 23; ++c) {
      const double rho2 = x[r] * x[r] + x[c] * x[c];
      const double expected = rho2 <= 1 + 1e-9 ? a * std::sqrt(3.0) * (2 * rho2 - 1) : 0.0;
      EXPECT_NEAR(map.At(r, c), expected, 1e-18);
    }
  }
  // theta = atan2(row coordinate, column coordinate): Z2 (x tilt) varies along columns.
  const PupilMap tilt = HeightMapFromNoll({0, 1e-7}, 23, 1.1);
  EXPECT_GT(tilt.At(11, 20), 0);
  EXPECT_LT(tilt.At(11, 2), 0);
  EXPECT_NEAR(tilt.At(2, 11), 0, 1e-20);
}

// A Noll Z4 mask of height a adds the phase 2 pi/l (n-1) a sqrt(3) (2 r^2 - 1): at l = l_ref
// that is defocus Phi = 4 sqrt(3) pi (n-1) a / l_ref plus a piston, so the in-focus PSF of the
// mask equals the flat mask's PSF at that defocus.
TEST(Noll, DefocusModeEqualsDefocusPhase) {
  const OpticsOptions options;
  const double a = 1e-7;
  const PupilMap mask = HeightMapFromNoll({0, 0, 0, a}, 23, 1.1);
  const PupilMap aperture = CircularAperture(23, 1.1);
  const double phi = 4 * std::sqrt(3.0) * M_PI * 0.5 * a / 530e-9;
  const auto masked = ComputePsf(aperture, PupilPhaseRad(mask, 530e-9, 1.5, 0, 530e-9, 1.1), 27);
  const auto defocused =
      ComputePsf(aperture, PupilPhaseRad(FlatHeightMap(23), 530e-9, 1.5, phi, 530e-9, 1.1), 27);
  const auto focused =
      ComputePsf(aperture, PupilPhaseRad(FlatHeightMap(23), 530e-9, 1.5, 0, 530e-9, 1.1), 27);
  double difference = 0, change = 0;
  for (size_t i = 0; i < masked.size(); ++i) {
    difference = std::max(difference, std::abs(masked[i] - defocused[i]));
    change = std::max(change, std::abs(focused[i] - defocused[i]));
  }
  EXPECT_LT(difference, 1e-12);
  EXPECT_GT(change, 1e-3);  // The defocus is large enough to matter.
}

TEST(PhaseCam3D, BasisShapeAndModes) {
  const ZernikeBasis basis = ReadZernikeBasis(ReferencePath("phasecam3d/zernike_basis_u2.txt"), 23);
  EXPECT_EQ(basis.modes, 55);
  ASSERT_EQ(basis.values.size(), 529u * 55);
  // Mode 0 is the aperture (piston); mode 1 is x (columns), mode 2 is y (rows).
  const PupilMap aperture = CircularAperture(23, 1.1);
  const std::vector<double> x = PupilCoordinates(23, 1.1);
  for (int r = 0; r < 23; ++r) {
    for (int c = 0; c < 23; ++c) {
      const size_t p = r * 23 + c;
      EXPECT_NEAR(basis.values[p * 55 + 0], aperture.At(r, c), 1e-7);
      EXPECT_NEAR(basis.values[p * 55 + 1], aperture.At(r, c) * x[c], 1e-7);
      EXPECT_NEAR(basis.values[p * 55 + 2], aperture.At(r, c) * x[r], 1e-7);
    }
  }
  EXPECT_THROW(ReadZernikeBasis(ReferencePath("phasecam3d/zernike_basis_u2.txt"), 21), Error);
}

TEST(PhaseCam3D, HeightIsReluOfBasisPlusReferenceWavelength) {
  const ZernikeBasis basis = ReadZernikeBasis(ReferencePath("phasecam3d/zernike_basis_u2.txt"), 23);
  // All-zero coefficients: the 530 nm offset everywhere (as in PhaseCam3D's HeightMap.txt,
  // which holds 5.3e-7 outside the aperture).
  const PupilMap flat = HeightMapFromPhaseCam3D(std::vector<double>(55, 0.0), basis, 530e-9);
  for (double h : flat.values)
    EXPECT_DOUBLE_EQ(h, 530e-9);
  // x tilt of 1 um: h = relu(1e-6 x + 530 nm), clipped at 0 for x < -0.53.
  const PupilMap tilt = HeightMapFromPhaseCam3D({0, 1e-6}, basis, 530e-9);
  const std::vector<double> x = PupilCoordinates(23, 1.1);
  EXPECT_NEAR(tilt.At(11, 16), 1e-6 * x[16] + 530e-9, 1e-13);
  EXPECT_EQ(tilt.At(11, 2), 0.0);
  EXPECT_DOUBLE_EQ(tilt.At(0, 0), 530e-9);  // Outside the aperture the basis is zero.
  EXPECT_THROW(HeightMapFromPhaseCam3D(std::vector<double>(56, 0.0), basis, 530e-9), Error);
}

}  // namespace
}  // namespace codedvo::optics
