// Depth metrics on hand-computed 3x3 examples; per-frame mean versus pixel pooling; file pairing.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "core/depth_io.h"
#include "core/error.h"
#include "evaluator/depth_eval.h"
#include "evaluator/depth_metrics.h"
#include "tests/core/test_dir.h"

namespace codedvo {
namespace {

Image Make3x3(std::initializer_list<float> values) {
  Image image(3, 3, 1);
  image.pixels.assign(values);
  return image;
}

const float kNan = std::numeric_limits<float>::quiet_NaN();

// Valid pixels (g, p): (1, 1), (2, 2.5), (3, 2), (4, 4), (1, 0.5). Excluded: g = 0, g = 7 > 6,
// g = NaN, p = -1.
Image Gt() {
  return Make3x3({1, 2, 3, 4, 0, 7, kNan, 2, 1});
}
Image Pred() {
  return Make3x3({1, 2.5f, 2, 4, 1, 3, 1, -1, 0.5f});
}

TEST(DepthMetrics, HandComputed3x3) {
  const DepthMetrics m = MetricsFromSums(AccumulateDepth(Gt(), Pred(), {}, "t"));
  EXPECT_EQ(m.valid_pixels, 5);
  // max(g/p, p/g) = 1, 1.25, 1.5, 1, 2; 1.25 is not < 1.25.
  EXPECT_DOUBLE_EQ(m.delta1, 2.0 / 5);
  EXPECT_DOUBLE_EQ(m.delta2, 4.0 / 5);
  EXPECT_DOUBLE_EQ(m.delta3, 4.0 / 5);
  // |g - p| = 0, 0.5, 1, 0, 0.5.
  EXPECT_DOUBLE_EQ(m.l1, 2.0 / 5);
  EXPECT_NEAR(m.abs_rel, (0.5 / 2 + 1.0 / 3 + 0.5 / 1) / 5, 1e-15);
  EXPECT_NEAR(m.sq_rel, (0.25 / 2 + 1.0 / 3 + 0.25 / 1) / 5, 1e-15);
  EXPECT_NEAR(m.rmse, std::sqrt(1.5 / 5), 1e-15);
  const double l1 = std::log(2.0 / 2.5), l2 = std::log(1.5), l3 = std::log(2.0);
  EXPECT_NEAR(m.rmse_log, std::sqrt((l1 * l1 + l2 * l2 + l3 * l3) / 5), 1e-15);
  // g < 3: (1, 1), (2, 2.5), (1, 0.5).
  EXPECT_EQ(m.near_pixels, 3);
  EXPECT_DOUBLE_EQ(m.l1_lt3, 1.0 / 3);
}

TEST(DepthMetrics, MaxDepthChangesTheValidSet) {
  DepthMetricOptions options;
  options.max_depth_m = 2.0;  // Keeps (1, 1), (2, 2.5), (1, 0.5).
  const DepthMetrics m = MetricsFromSums(AccumulateDepth(Gt(), Pred(), options, "t"));
  EXPECT_EQ(m.valid_pixels, 3);
  EXPECT_DOUBLE_EQ(m.l1, 1.0 / 3);
  EXPECT_DOUBLE_EQ(m.delta1, 1.0 / 3);
}

TEST(DepthMetrics, PerFrameMeanDiffersFromPooling) {
  const Image exact = Make3x3({2, 2, 2, 2, 2, 2, 2, 2, 2});
  const DepthSums a = AccumulateDepth(Gt(), Pred(), {}, "a");
  const DepthSums b = AccumulateDepth(exact, exact, {}, "b");
  const DepthMetrics mean = MeanOverFrames({MetricsFromSums(a), MetricsFromSums(b)});
  EXPECT_DOUBLE_EQ(mean.l1, (0.4 + 0.0) / 2);
  EXPECT_DOUBLE_EQ(mean.delta1, (0.4 + 1.0) / 2);
  EXPECT_DOUBLE_EQ(mean.l1_lt3, (1.0 / 3 + 0.0) / 2);
  EXPECT_EQ(mean.valid_pixels, 14);
  DepthSums pooled = a;
  pooled.Add(b);
  EXPECT_DOUBLE_EQ(MetricsFromSums(pooled).l1, 2.0 / 14);
}

TEST(DepthMetrics, SizeMismatchNamesBoth) {
  try {
    AccumulateDepth(Gt(), Image(4, 3, 1, 1.0f), {}, "pred.exr vs gt.exr");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("pred.exr vs gt.exr: size mismatch, ground truth is 3x3 "
                                         "but prediction is 4x3"),
              std::string::npos);
  }
}

TEST(DepthEval, PairsByStemAcrossFormatsAndAverages) {
  testing::TempDir dir;
  WriteDepth(dir / "gt/000000.exr", Gt(), 1.0);
  WriteDepth(dir / "gt/000001.png", Make3x3({2, 2, 2, 2, 2, 2, 2, 2, 2}), 5000.0);
  WriteDepth(dir / "pred/000000.npy", Pred(), 1.0);
  WriteDepth(dir / "pred/000001.png", Make3x3({2, 2, 2, 2, 2, 2, 2, 2, 2}), 1000.0);
  const auto pairs = PairDepthFiles(dir / "gt", dir / "pred");
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[1].stem, "000001");
  DepthEvalOptions options;
  options.gt_depth_scale = 5000;
  options.pred_depth_scale = 1000;
  const DepthEvalResult result = EvaluateDepth(pairs, options);
  EXPECT_DOUBLE_EQ(result.mean.l1, 0.2);
  EXPECT_DOUBLE_EQ(result.frames[0].metrics.l1, 0.4);
  EXPECT_EQ(DepthPerFrameCsv(result).rfind(
                "stem,valid_pixels,delta1,delta2,delta3,abs_rel,sq_rel,rmse,rmse_log,l1,l1_lt3\n"
                "000000,5,0.4,0.8,0.8,",
                0),
            0u);
  // Missing partners are errors naming the stem / file.
  WriteDepth(dir / "pred/000002.exr", Pred(), 1.0);
  try {
    PairDepthFiles(dir / "gt", dir / "pred");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("000002.exr: prediction has no ground truth with stem "
                                         "'000002'"),
              std::string::npos);
  }
  std::filesystem::remove(dir / "pred/000002.exr");
  std::filesystem::remove(dir / "pred/000001.png");
  try {
    PairDepthFiles(dir / "gt", dir / "pred");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("000001.png: ground truth has no prediction"),
              std::string::npos);
  }
}

}  // namespace
}  // namespace codedvo
