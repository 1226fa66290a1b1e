// The published CodedVO bank is reproduced from PhaseCam3D's trained height map with the
// default parameters. This pins every convention: FFT sign, row/column order, flips, padding,
// normalisation, cropping, wavelength scaling of the defocus phase.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "optics/phase_mask.h"
#include "optics/psf.h"
#include "optics/psf_bank_io.h"
#include "tests/optics/optics_test_util.h"

namespace codedvo::optics {
namespace {

// Max over layers and channels of max|a - b| / peak(b) for that layer and channel.
double MaxRelativeError(const PsfBank& a, const PsfBank& b) {
  double worst = 0;
  const int k = b.kernel_size;
  for (int d = 0; d < b.DepthCount(); ++d) {
    for (int c = 0; c < 3; ++c) {
      double peak = 0, error = 0;
      for (int r = 0; r < k; ++r) {
        for (int col = 0; col < k; ++col) {
          peak = std::max(peak, static_cast<double>(b.At(d, r, col, c)));
          error = std::max(error,
                           std::abs(static_cast<double>(a.At(d, r, col, c)) - b.At(d, r, col, c)));
        }
      }
      worst = std::max(worst, error / peak);
    }
  }
  return worst;
}

TEST(PublishedBank, ReproducedFromTrainedHeightMap) {
  const OpticsOptions options;
  const PsfBank published =
      ReadPsfBank(testing::ReferencePath("codedvo/phasecam-psfs-27.npy"), options.DepthsM());
  const PupilMap height = ReadHeightMap(testing::ReferencePath("phasecam3d/trained_HeightMap.txt"),
                                        options.pupil_samples);
  const PupilMap aperture = CircularAperture(options.pupil_samples, options.pupil_extent);
  const PsfBank computed = ComputePsfBank(height, aperture, options);
  ASSERT_EQ(computed.DepthCount(), 27);
  ASSERT_EQ(computed.kernel_size, 23);
  const double error = MaxRelativeError(computed, published);
  std::printf("max relative error vs published bank: %.3g\n", error);
  EXPECT_LT(error, 1e-5);

  // The published PSFs are not 180-degree symmetric and not transposition symmetric, so a
  // flipped or transposed convention would fail the comparison above.
  PsfBank rotated = computed, transposed = computed;
  const int k = computed.kernel_size;
  for (int d = 0; d < computed.DepthCount(); ++d) {
    for (int r = 0; r < k; ++r) {
      for (int col = 0; col < k; ++col) {
        for (int c = 0; c < 3; ++c) {
          const size_t i = ((static_cast<size_t>(d) * k + r) * k + col) * 3 + c;
          rotated.values[i] = computed.At(d, k - 1 - r, k - 1 - col, c);
          transposed.values[i] = computed.At(d, col, r, c);
        }
      }
    }
  }
  EXPECT_GT(MaxRelativeError(rotated, published), 1e-2);
  EXPECT_GT(MaxRelativeError(transposed, published), 1e-2);
}

}  // namespace
}  // namespace codedvo::optics
