// PSF banks resampled to a coarser pixel pitch (optics/psf_resample.h): kernel sizes, the
// integral against a brute-force one, energy and centre kept, the published bank through
// BankSource, and bad ratios.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "core/error.h"
#include "optics/bank_source.h"
#include "optics/psf_resample.h"
#include "tests/optics/optics_test_util.h"
#include "tests/test_util.h"

namespace codedvo::optics {
namespace {

using testing::ErrorOf;

PsfBank RandomBank(int depths, int kernel_size, unsigned seed) {
  PsfBank bank;
  for (int d = 0; d < depths; ++d)
    bank.depths_m.push_back(1.0 + d);
  bank.kernel_size = kernel_size;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  bank.values.resize(static_cast<size_t>(depths) * kernel_size * kernel_size * 3);
  for (float& v : bank.values)
    v = u(rng);
  return bank;
}

// New pixel (row, col) by the midpoint rule on n x n subsamples: each subsample takes the old
// pixel it falls in. With n a multiple of the subsamples per old-pixel boundary offset, every
// subsample lies inside one old pixel and the sum is exact.
double BruteForce(const PsfBank& bank, int new_size, double s, int d, int row, int col, int c) {
  const int n = 12;
  const int k = bank.kernel_size;
  double sum = 0.0;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      const double y = (row - new_size / 2.0 + (a + 0.5) / n) * s + k / 2.0;
      const double x = (col - new_size / 2.0 + (b + 0.5) / n) * s + k / 2.0;
      const int i = static_cast<int>(std::floor(y));
      const int j = static_cast<int>(std::floor(x));
      if (i >= 0 && i < k && j >= 0 && j < k) sum += bank.At(d, i, j, c);
    }
  }
  return sum * s * s / (n * n);
}

TEST(PsfResample, KernelSizeIsTheSmallestOddSideThatCoversTheOldOne) {
  EXPECT_EQ(ResampledKernelSize(23, 1.0), 23);
  EXPECT_EQ(ResampledKernelSize(23, 2.0), 13);  // 11.5 -> 12 -> odd.
  EXPECT_EQ(ResampledKernelSize(23, 4.0), 7);   // 5.75 -> 6 -> odd.
  EXPECT_EQ(ResampledKernelSize(23, 1.5), 17);  // 15.3 -> 16 -> odd.
  EXPECT_EQ(ResampledKernelSize(27, 3.0), 9);   // Exactly 9.
  EXPECT_EQ(ResampledKernelSize(23, 23.0), 1);
}

TEST(PsfResample, EachNewPixelIsTheKernelsIntegralOverItsArea) {
  const PsfBank bank = RandomBank(2, 5, 7);
  for (const double s : {1.5, 2.0, 3.0}) {
    const PsfBank out = ResamplePsfBank(bank, s);
    ASSERT_EQ(out.kernel_size, ResampledKernelSize(5, s)) << s;
    for (int d = 0; d < 2; ++d)
      for (int r = 0; r < out.kernel_size; ++r)
        for (int col = 0; col < out.kernel_size; ++col)
          for (int c = 0; c < 3; ++c)
            ASSERT_NEAR(out.At(d, r, col, c), BruteForce(bank, out.kernel_size, s, d, r, col, c),
                        1e-5)
                << "ratio " << s << " depth " << d << " at " << r << "," << col << " channel " << c;
  }
}

TEST(PsfResample, KeepsEveryKernelsSumAndACentredPoint) {
  const PsfBank bank = RandomBank(3, 9, 11);
  const PsfBank out = ResamplePsfBank(bank, 2.5);
  EXPECT_EQ(out.kernel_size, 5);  // 3.6 -> 4 -> 5.
  for (int d = 0; d < 3; ++d)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(out.Sum(d, c), bank.Sum(d, c), 1e-4 * bank.Sum(d, c));

  PsfBank point = RandomBank(1, 9, 1);
  std::fill(point.values.begin(), point.values.end(), 0.0f);
  for (int c = 0; c < 3; ++c)
    point.values[((4 * 9) + 4) * 3 + c] = 1.0f;  // The centre (4, 4).
  const PsfBank point_out = ResamplePsfBank(point, 3.0);
  ASSERT_EQ(point_out.kernel_size, 3);
  for (int c = 0; c < 3; ++c)
    EXPECT_FLOAT_EQ(point_out.At(0, 1, 1, c), 1.0f);
  EXPECT_FLOAT_EQ(point_out.Sum(0, 0), 1.0f);
}

TEST(PsfResample, RatioOneIsTheBankItselfAndLaterRatiosAreRecorded) {
  const PsfBank bank = RandomBank(2, 7, 3);
  const PsfBank same = ResamplePsfBank(bank, 1.0);
  EXPECT_EQ(same.values, bank.values);
  EXPECT_FALSE(same.parameters.contains("pixel_pitch_ratio"));
  const PsfBank out = ResamplePsfBank(bank, 2.0);
  EXPECT_EQ(out.depths_m, bank.depths_m);
  EXPECT_EQ(out.wavelengths_m, bank.wavelengths_m);
  EXPECT_EQ(out.parameters["pixel_pitch_ratio"], 2.0);
  EXPECT_NO_THROW(out.Check("resampled"));
}

TEST(PsfResample, ThePublishedBankThroughItsSourceAtTwiceThePitch) {
  BankSource source;
  source.bank = testing::ReferencePath("codedvo/phasecam-psfs-27.npy");
  const PsfBank bank = ResolveBank(source, OpticsOptions());
  source.pixel_pitch_ratio = 2.0;
  const PsfBank out = ResolveBank(source, OpticsOptions());
  EXPECT_EQ(out.kernel_size, 13);
  EXPECT_EQ(out.DepthCount(), 27);
  EXPECT_EQ(source.ToJson()["pixel_pitch_ratio"], 2.0);
  for (int d = 0; d < 27; d += 13)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(out.Sum(d, c), bank.Sum(d, c), 1e-5) << d << c;
  // B sums to 1 in the published bank (README of ../shared/reference); so does its resampling.
  EXPECT_NEAR(out.Sum(0, 2), 1.0, 1e-5);
}

TEST(PsfResample, BadRatiosNameTheRatio) {
  const PsfBank bank = RandomBank(1, 5, 2);
  for (const double s : {0.5, 6.0, std::numeric_limits<double>::quiet_NaN()}) {
    const std::string message = ErrorOf([&] { ResamplePsfBank(bank, s); });
    EXPECT_NE(message.find("pixel pitch ratio"), std::string::npos) << message;
    EXPECT_NE(message.find("[1, 5]"), std::string::npos) << message;
  }
  BankSource source;
  source.bank = "bank.npy";
  source.pixel_pitch_ratio = 0.5;
  const std::string message = ErrorOf([&] { source.Check(true); });
  EXPECT_NE(message.find("pixel_pitch_ratio"), std::string::npos) << message;
}

}  // namespace
}  // namespace codedvo::optics
