#include "core/depth_layers.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace codedvo {
namespace {

TEST(DepthLayers, LinspaceRoundsAsNumpy) {
  // numpy.linspace computes i * step + start; start + (end - start) * i / (n - 1) differs in the
  // last bit for 13 of these 64 samples, which moved pixels between layers at boundaries.
  const std::vector<double> d = LinspaceDepthsM(0.25, 10.0, 64);
  ASSERT_EQ(d.size(), 64u);
  const double step = (10.0 - 0.25) / 63;
  int differs_from_ratio_form = 0;
  for (int i = 0; i < 63; ++i) {
    EXPECT_EQ(d[i], i * step + 0.25) << i;
    differs_from_ratio_form += d[i] != 0.25 + (10.0 - 0.25) * i / 63;
  }
  EXPECT_EQ(d.back(), 10.0);
  EXPECT_GT(differs_from_ratio_form, 0);
  EXPECT_EQ(LinspaceDepthsM(2.0, 2.0, 1), std::vector<double>{2.0});
}

TEST(DepthLayers, LinspaceRejectsBadRanges) {
  EXPECT_THROW(LinspaceDepthsM(0.0, 1.0, 3), Error);
  EXPECT_THROW(LinspaceDepthsM(2.0, 1.0, 3), Error);
  EXPECT_THROW(LinspaceDepthsM(1.0, 1.0, 3), Error);
  EXPECT_THROW(LinspaceDepthsM(0.5, 6.0, 0), Error);
}

TEST(DepthLayers, NearestInInverseDepthTiesGoToTheNearerLayer) {
  const std::vector<double> d = {0.5, 2.0};  // Boundary at 1/d = 1.25, d = 0.8 (exact here).
  ASSERT_EQ(1.0 / 0.8, 1.25);
  EXPECT_EQ(NearestLayerInInverseDepth(0.8, d), 0);
  EXPECT_EQ(NearestLayerInInverseDepth(0.8000001, d), 1);
  EXPECT_EQ(NearestLayerInInverseDepth(0.7999999, d), 0);
  // 1.2 m is nearer 0.5 m in depth, but nearer 2 m in inverse depth (0.83 vs 2 and 0.5).
  EXPECT_EQ(NearestLayerInInverseDepth(1.2, d), 1);
  EXPECT_EQ(NearestLayerInInverseDepth(0.01, d), 0);
  EXPECT_EQ(NearestLayerInInverseDepth(1e9, d), 1);
}

TEST(DepthLayers, CheckDepthSamplesNamesTheProblem) {
  EXPECT_NO_THROW(CheckDepthSamples({0.5, 1.0}, "camera.json"));
  try {
    CheckDepthSamples({0.5, 0.5}, "camera.json: layer_depths_m");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera.json: layer_depths_m"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("increase"), std::string::npos);
  }
  EXPECT_THROW(CheckDepthSamples({}, "x"), Error);
  EXPECT_THROW(CheckDepthSamples({-1.0}, "x"), Error);
}

}  // namespace
}  // namespace codedvo

namespace codedvo {
namespace {

// The precomputed boundaries give NearestLayerInInverseDepth's answer everywhere, ties
// (depths exactly on a boundary) and both ends included.
TEST(DepthLayers, InverseDepthLayersAgreesWithTheOneRule) {
  const std::vector<double> depths = LinspaceDepthsM(0.5, 6.0, 27);
  const InverseDepthLayers layers(depths);
  std::vector<double> probes = {0.01, 0.5, 6.0, 100.0};
  for (int i = 0; i < 20000; ++i)
    probes.push_back(0.3 + 7.0 * i / 20000.0);
  for (size_t j = 0; j + 1 < depths.size(); ++j)  // Exactly on each boundary.
    probes.push_back(1.0 / (0.5 * (1.0 / depths[j] + 1.0 / depths[j + 1])));
  int mismatches = 0;
  for (double d : probes)
    mismatches += layers.Nearest(d) != NearestLayerInInverseDepth(d, depths);
  EXPECT_EQ(mismatches, 0);
  EXPECT_EQ(layers.Nearest(0.01), 0);
  EXPECT_EQ(layers.Nearest(100.0), 26);
  EXPECT_EQ(InverseDepthLayers({2.0}).Nearest(0.1), 0);
  // Past 64 boundaries it searches instead of counting: the same answers.
  const std::vector<double> many = LinspaceDepthsM(0.25, 10.0, 200);
  const InverseDepthLayers searched(many);
  for (double d : probes)
    mismatches += searched.Nearest(d) != NearestLayerInInverseDepth(d, many);
  EXPECT_EQ(mismatches, 0);
}

}  // namespace
}  // namespace codedvo
