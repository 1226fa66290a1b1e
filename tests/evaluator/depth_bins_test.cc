// Depth errors by ground-truth depth range (evaluator/depth_bins.h) on a hand-computed row:
// which bin a pixel lands in (edges included at the bottom, the last bin's top too), the
// figures, empty bins, pooling, and bad edges; and the bins of EvaluateDepth.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/depth_io.h"
#include "core/error.h"
#include "evaluator/depth_bins.h"
#include "evaluator/depth_eval.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

using testing::ErrorOf;

Image Row(std::initializer_list<float> values) {
  Image image(static_cast<int>(values.size()), 1, 1);
  image.pixels.assign(values);
  return image;
}

const float kNan = std::numeric_limits<float>::quiet_NaN();

// Edges 0, 1, 2, 4. Valid (g, p): (0.5, 0.5) -> bin 0; (1, 1.5), (1.5, 1.6) -> bin 1 (1 is
// the bin's lower edge); (4, 3) -> bin 2 (the last edge, included). Left out: g = 0, g = NaN,
// g = 7 > max depth, p = 0; g = 5 is valid but beyond the edges.
Image Gt() {
  return Row({0.5f, 1.0f, 1.5f, 4.0f, 0.0f, kNan, 7.0f, 2.0f, 5.0f});
}
Image Pred() {
  return Row({0.5f, 1.5f, 1.6f, 3.0f, 1.0f, 1.0f, 7.0f, 0.0f, 5.0f});
}

TEST(DepthBins, HandComputedRow) {
  DepthBinSums sums({0.0, 1.0, 2.0, 4.0});
  AccumulateDepthBins(Gt(), Pred(), DepthMetricOptions(), "row", &sums);
  EXPECT_EQ(sums.pixels, (std::vector<int64_t>{1, 2, 1}));
  // Ratios 1; 1.5 and 1.0667; 1.333: hits 1, 1, 0.
  EXPECT_EQ(sums.delta1_hits, (std::vector<int64_t>{1, 1, 0}));
  const nlohmann::json bins = DepthBinsJson(sums);
  ASSERT_EQ(bins.size(), 3u);
  EXPECT_DOUBLE_EQ(bins[1]["from_m"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(bins[1]["to_m"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(bins[1]["share"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(bins[1]["delta1"].get<double>(), 0.5);
  EXPECT_NEAR(bins[1]["l1"].get<double>(), (0.5 + 0.1) / 2, 1e-6);
  EXPECT_DOUBLE_EQ(bins[1]["mean_gt_m"].get<double>(), 1.25);
  EXPECT_NEAR(bins[1]["mean_pred_m"].get<double>(), 1.55, 1e-6);
  EXPECT_DOUBLE_EQ(bins[2]["l1"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(bins[2]["mean_pred_m"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(bins[0]["share"].get<double>() + bins[1]["share"].get<double>() +
                       bins[2]["share"].get<double>(),
                   1.0);
}

TEST(DepthBins, AnEmptyBinIsNullAndSumsPool) {
  DepthBinSums sums({0.0, 1.0, 2.0, 3.0});
  AccumulateDepthBins(Row({0.5f, 2.5f}), Row({0.5f, 2.0f}), DepthMetricOptions(), "a", &sums);
  const nlohmann::json bins = DepthBinsJson(sums);
  EXPECT_EQ(bins[1]["pixels"], 0);
  EXPECT_TRUE(bins[1]["delta1"].is_null());
  EXPECT_TRUE(bins[1]["mean_pred_m"].is_null());
  EXPECT_DOUBLE_EQ(bins[1]["share"].get<double>(), 0.0);

  DepthBinSums other({0.0, 1.0, 2.0, 3.0});
  AccumulateDepthBins(Row({1.5f}), Row({1.0f}), DepthMetricOptions(), "b", &other);
  sums.Add(other);
  EXPECT_EQ(sums.pixels, (std::vector<int64_t>{1, 1, 1}));
  EXPECT_DOUBLE_EQ(sums.abs_err[1], 0.5);
  EXPECT_NE(ErrorOf([&] {
              sums.Add(DepthBinSums({0.0, 6.0}));
            }).find("other edges"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              AccumulateDepthBins(Row({1.0f}), Row({1.0f, 2.0f}), {}, "pair", &sums);
            }).find("pair"),
            std::string::npos);
}

TEST(DepthBins, BadEdgesNameTheOption) {
  DepthEvalOptions options;
  for (const std::vector<double>& edges :
       {std::vector<double>{1.0}, {0.0, 2.0, 2.0}, {-1.0, 1.0}, {0.0, kNan}}) {
    options.bin_edges_m = edges;
    const std::string message = ErrorOf([&] { options.Check(); });
    EXPECT_NE(message.find("bin_edges_m"), std::string::npos) << message;
  }
  options.bin_edges_m = {};  // No bins.
  EXPECT_NO_THROW(options.Check());
}

TEST(DepthBins, EvaluateDepthPoolsTheFramesBins) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "gt");
  std::filesystem::create_directories(dir / "pred");
  WriteDepth(dir / "gt/a.exr", Row({0.5f, 1.5f}), 1.0);
  WriteDepth(dir / "pred/a.exr", Row({0.5f, 1.0f}), 1.0);
  WriteDepth(dir / "gt/b.exr", Row({2.5f, 5.0f}), 1.0);
  WriteDepth(dir / "pred/b.exr", Row({2.5f, 2.5f}), 1.0);
  DepthEvalOptions options;  // The default edges 0, 1, 1.5, 2, 3, 4, 6.
  const DepthEvalResult r = EvaluateDepth(PairDepthFiles(dir / "gt", dir / "pred"), options);
  EXPECT_EQ(r.bins.edges_m, kDefaultDepthBinEdgesM);
  EXPECT_EQ(r.bins.pixels, (std::vector<int64_t>{1, 0, 1, 1, 0, 1}));  // 0.5, 1.5, 2.5, 5.
  EXPECT_DOUBLE_EQ(r.bins.pred_sum[5], 2.5);
  options.bin_edges_m = {};
  EXPECT_EQ(EvaluateDepth(PairDepthFiles(dir / "gt", dir / "pred"), options).bins.BinCount(), 0);
}

}  // namespace
}  // namespace codedvo
