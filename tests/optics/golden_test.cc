// Golden regression: the Fisher-mask bank recomputed with the default optics matches
// tests/golden/fisher_bank.exr (regenerate with `make golden`) to 1e-6 of each layer's peak.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "optics/bank_source.h"
#include "optics/psf_bank_io.h"

namespace codedvo::optics {
namespace {

TEST(Golden, FisherMaskBankMatches) {
  const OpticsOptions options;
  const PsfBank golden = ReadPsfBank(std::string(CODEDVO_TEST_DIR) + "/golden/fisher_bank.exr", {});
  const PsfBank fresh = FisherGoldenBank(std::string(CODEDVO_SHARED_DIR) + "/reference");
  ASSERT_EQ(golden.depths_m, fresh.depths_m);
  ASSERT_EQ(golden.kernel_size, fresh.kernel_size);
  EXPECT_EQ(golden.parameters["optics"], options.ToJson());
  EXPECT_EQ(golden.parameters["mask"]["file"], "FisherMask_HeightMap.txt");
  const size_t layer = static_cast<size_t>(fresh.kernel_size) * fresh.kernel_size * 3;
  for (int d = 0; d < fresh.DepthCount(); ++d) {
    double delta = 0, peak = 0;
    for (size_t i = d * layer; i < (d + 1) * layer; ++i) {
      delta = std::max(delta, static_cast<double>(std::abs(fresh.values[i] - golden.values[i])));
      peak = std::max(peak, static_cast<double>(golden.values[i]));
    }
    EXPECT_LE(delta, 1e-6 * peak) << "layer " << d << " (" << fresh.depths_m[d] << " m)";
  }
}

}  // namespace
}  // namespace codedvo::optics
