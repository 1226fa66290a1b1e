// Physics of the PSF model: each test fails when the Fourier optics is wrong (padding,
// normalisation, centring, defocus scaling, orientation).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "optics/psf.h"
#include "tests/optics/optics_test_util.h"

namespace codedvo::optics {
namespace {

using testing::ReferencePath;

// A circular aperture r <= 1 on linspace(-1, 1, samples) (radius (samples - 1) / 2 samples).
PupilMap UnitDisc(int samples) {
  return CircularAperture(samples, 1.0);
}

double Sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v)
    s += x;
  return s;
}

// RMS distance from the centre sample (grid / 2, grid / 2).
double RmsRadius(const std::vector<double>& psf, int grid) {
  double moment = 0;
  for (int r = 0; r < grid; ++r) {
    for (int c = 0; c < grid; ++c) {
      const double dy = r - grid / 2, dx = c - grid / 2;
      moment += (dx * dx + dy * dy) * psf[r * grid + c];
    }
  }
  return std::sqrt(moment / Sum(psf));
}

PupilMap Fisher() {
  return ReadHeightMap(ReferencePath("phasecam3d/FisherMask_HeightMap.txt"), 23);
}

TEST(Airy, ClearApertureInFocusIsTheAiryPattern) {
  constexpr int kSamples = 65;  // Aperture radius 32 samples, diameter D = 64 samples.
  constexpr int kGrid = 1024;   // Fine padding: 16 FFT bins per lambda / D.
  const PupilMap aperture = UnitDisc(kSamples);
  const std::vector<double> psf =
      ComputePsf(aperture, std::vector<double>(aperture.values.size(), 0.0), kGrid);
  const int centre = kGrid / 2;
  const double peak = psf[centre * kGrid + centre];
  EXPECT_EQ(*std::max_element(psf.begin(), psf.end()), peak);

  // The radius of the sampled disc with the same area (the area fixes the Fourier peak).
  double count = 0;
  for (double a : aperture.values)
    count += a;
  const double radius = std::sqrt(count / M_PI);

  // First dark ring: 1.22 lambda / D, i.e. 1.22 kGrid / D bins, located along the row to a
  // fraction of a bin by a parabola through the discrete minimum.
  auto at = [&](int k) { return psf[centre * kGrid + centre + k]; };
  int k = 1;
  while (at(k + 1) < at(k))
    ++k;
  const double offset = 0.5 * (at(k - 1) - at(k + 1)) / (at(k - 1) - 2 * at(k) + at(k + 1));
  const double dark_ring = k + offset;
  const double expected = 1.22 * kGrid / 64.0;
  EXPECT_NEAR(dark_ring / expected, 1.0, 0.02) << "dark ring at " << dark_ring;
  EXPECT_LT(at(k) / peak, 1e-3);

  // The profile follows [2 J1(x) / x]^2, x = 2 pi radius k / kGrid, over the first rings, along
  // a row and a diagonal.
  double worst = 0;
  for (int i = 1; i < 60; ++i) {
    const double x = 2 * M_PI * radius * i / kGrid;
    const double airy = std::pow(2 * std::cyl_bessel_j(1.0, x) / x, 2);
    worst = std::max(worst, std::abs(at(i) / peak - airy));
  }
  for (int i = 1; i < 40; ++i) {
    const double x = 2 * M_PI * radius * i * std::sqrt(2.0) / kGrid;
    const double airy = std::pow(2 * std::cyl_bessel_j(1.0, x) / x, 2);
    worst = std::max(worst, std::abs(psf[(centre + i) * kGrid + centre + i] / peak - airy));
  }
  EXPECT_LT(worst, 5e-3);
  // Peak intensity of a normalised PSF: |sum A|^2 / (N^2 sum A^2) = count / N^2.
  EXPECT_NEAR(peak, count / (double(kGrid) * kGrid), 1e-12);
}

TEST(Energy, UncroppedPsfSumsToOne) {
  const OpticsOptions options;
  const PupilMap mask = Fisher();
  const PupilMap aperture = CircularAperture(23, 1.1);
  for (int grid : {23, 27, 31, 64}) {
    for (double depth : {0.5, 0.85, 2.0, 6.0}) {
      for (double wavelength : options.wavelengths_m) {
        const auto phase =
            PupilPhaseRad(mask, wavelength, 1.5, options.DefocusPhaseRad(depth), 530e-9, 1.1);
        EXPECT_NEAR(Sum(ComputePsf(aperture, phase, grid)), 1.0, 1e-12) << grid;
      }
    }
  }
  // A partly transmitting aperture: normalised by sum A^2, still sums to 1.
  PupilMap grey = aperture;
  for (double& a : grey.values)
    a *= 0.3;
  EXPECT_NEAR(Sum(ComputePsf(grey, std::vector<double>(529, 0.2), 31)), 1.0, 1e-12);
}

TEST(Energy, BankChannelsCroppedFromLargerGridsLoseEnergy) {
  const PsfBank bank = ComputePsfBank(Fisher(), CircularAperture(23, 1.1), OpticsOptions());
  for (int d = 0; d < bank.DepthCount(); ++d) {
    EXPECT_NEAR(bank.Sum(d, 2), 1.0, 1e-5);  // B: grid 23 = kernel, nothing cropped.
    EXPECT_LT(bank.Sum(d, 0), 1.0);
    EXPECT_LT(bank.Sum(d, 1), 1.0);
    EXPECT_GT(bank.Sum(d, 0), 0.5);
  }
}

TEST(Symmetry, RotationallySymmetricMaskGivesSymmetricPsf) {
  constexpr int kGrid = 31;
  const std::vector<double> x = PupilCoordinates(23, 1.1);
  PupilMap mask = FlatHeightMap(23);
  for (int r = 0; r < 23; ++r) {
    for (int c = 0; c < 23; ++c) {
      const double rho2 = x[r] * x[r] + x[c] * x[c];
      mask.values[r * 23 + c] = 4e-7 * rho2 * rho2 - 3e-7 * rho2;
    }
  }
  const PupilMap aperture = CircularAperture(23, 1.1);
  auto asymmetry = [&](const PupilMap& m) {
    const auto psf = ComputePsf(aperture, PupilPhaseRad(m, 610e-9, 1.5, 3.0, 530e-9, 1.1), kGrid);
    double worst = 0, peak = *std::max_element(psf.begin(), psf.end());
    auto at = [&](int r, int c) { return psf[r * kGrid + c]; };
    for (int r = 0; r < kGrid; ++r) {
      for (int c = 0; c < kGrid; ++c) {
        // Mirror images about the centre sample 15 (index 30 - i) and the transpose.
        for (double other : {at(c, r), at(kGrid - 1 - r, c), at(r, kGrid - 1 - c)})
          worst = std::max(worst, std::abs(at(r, c) - other) / peak);
      }
    }
    return worst;
  };
  EXPECT_LT(asymmetry(mask), 1e-12);
  EXPECT_GT(asymmetry(Fisher()), 1e-2);  // An asymmetric mask is caught.
}

TEST(Defocus, SpreadGrowsWithInverseDepthDistance) {
  const OpticsOptions options;
  const PupilMap flat = FlatHeightMap(23);
  const PupilMap aperture = CircularAperture(23, 1.1);
  constexpr int kGrid = 96;  // Wide enough that the largest blur does not wrap around.
  const std::vector<double> depths = {0.5, 0.6, 0.7, 0.8, 0.85, 0.9, 1.0, 1.5, 2.0, 3.0, 6.0};
  std::vector<std::pair<double, double>> spread;  // (|1/d - 1/d_f|, RMS radius)
  for (double d : depths) {
    const auto psf = ComputePsf(
        aperture, PupilPhaseRad(flat, 530e-9, 1.5, options.DefocusPhaseRad(d), 530e-9, 1.1), kGrid);
    spread.push_back({std::abs(1 / d - 1 / options.focus_distance_m), RmsRadius(psf, kGrid)});
  }
  std::sort(spread.begin(), spread.end());
  for (size_t i = 1; i < spread.size(); ++i) {
    EXPECT_GT(spread[i].second, spread[i - 1].second + 1e-3)
        << "|1/d - 1/df| = " << spread[i].first;
  }
  // Geometric optics: the blur radius in FFT bins is |dphi/dx| kGrid / (2 pi) with
  // dphi/dx = 2 Phi r dx per sample at the rim (r = 1, dx = 0.1); the RMS radius of a uniform
  // disc of radius b is b / sqrt(2). At 6 m, Phi = -13 rad: large blur, diffraction minor.
  const double phi = std::abs(options.DefocusPhaseRad(6.0));
  const double geometric = 2 * phi * 0.1 * kGrid / (2 * M_PI) / std::sqrt(2.0);
  EXPECT_NEAR(spread.back().second / geometric, 1.0, 0.1);
}

TEST(DistinctDepths, FisherMaskPsfsDifferBetweenDepths) {
  const PsfBank bank = ComputePsfBank(Fisher(), CircularAperture(23, 1.1), OpticsOptions());
  const int k = bank.kernel_size;
  double closest = 1e9;
  for (int i = 0; i < bank.DepthCount(); ++i) {
    for (int j = i + 1; j < bank.DepthCount(); ++j) {
      double difference = 0, total = 0;
      for (int r = 0; r < k; ++r) {
        for (int c = 0; c < k; ++c) {
          for (int ch = 0; ch < 3; ++ch) {
            difference += std::abs(bank.At(i, r, c, ch) - bank.At(j, r, c, ch));
            total += bank.At(i, r, c, ch);
          }
        }
      }
      closest = std::min(closest, difference / total);
    }
  }
  std::printf("closest pair of depth layers: relative L1 difference %.4f\n", closest);
  EXPECT_GT(closest, 5e-3);
}

TEST(Orientation, PupilTiltAlongColumnsMovesThePsfToHigherColumns) {
  // phase = 2 pi s j / N_c along pupil columns j: the forward DFT puts the peak s bins to the
  // right of the centre, same row. This is the PhaseCam3D/CodedVO convention (pinned by the
  // published-bank test); a flipped or transposed implementation moves it elsewhere.
  constexpr int kGrid = 32, kShift = 3;
  const PupilMap aperture = CircularAperture(23, 1.1);
  std::vector<double> phase(529);
  for (int r = 0; r < 23; ++r) {
    for (int c = 0; c < 23; ++c)
      phase[r * 23 + c] = 2 * M_PI * kShift * c / kGrid;
  }
  const auto psf = ComputePsf(aperture, phase, kGrid);
  const auto peak = std::max_element(psf.begin(), psf.end()) - psf.begin();
  EXPECT_EQ(peak / kGrid, kGrid / 2);
  EXPECT_EQ(peak % kGrid, kGrid / 2 + kShift);
}

TEST(ComputePsf, BadInputsAreErrors) {
  const PupilMap aperture = CircularAperture(23, 1.1);
  EXPECT_THROW(ComputePsf(aperture, std::vector<double>(10, 0.0), 31), Error);
  EXPECT_THROW(ComputePsf(aperture, std::vector<double>(529, 0.0), 21), Error);
  EXPECT_THROW(ComputePsf(FlatHeightMap(23), std::vector<double>(529, 0.0), 31), Error);
  EXPECT_THROW(ComputePsfBank(FlatHeightMap(21), aperture, OpticsOptions()), Error);
}

}  // namespace
}  // namespace codedvo::optics
