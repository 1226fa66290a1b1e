#include "core/synthetic_rgbd.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace codedvo {
namespace {

TEST(SyntheticRgbd, PlanesSitAtTheirDepths) {
  SyntheticRgbdOptions options;
  const RgbdFrame frame = MakeSyntheticRgbd(options);
  ASSERT_EQ(frame.depth_m.width, 640);
  EXPECT_FLOAT_EQ(frame.depth_m.At(5, 5), 4.5f);      // Back wall.
  EXPECT_FLOAT_EQ(frame.depth_m.At(150, 150), 1.6f);  // Middle board.
  EXPECT_FLOAT_EQ(frame.depth_m.At(500, 400), 0.7f);  // Near card occludes the board.
  for (float v : frame.rgb_linear.pixels) {
    ASSERT_GE(v, 0.0f);
    ASSERT_LE(v, 1.0f);
  }
}

TEST(SyntheticRgbd, SlantedFloorSpansTheRangeAndSeedChangesTexture) {
  SyntheticRgbdOptions options;
  options.slanted_floor = true;
  const RgbdFrame frame = MakeSyntheticRgbd(options);
  EXPECT_NEAR(frame.depth_m.At(5, 479), 0.7f, 1e-5);
  EXPECT_GT(frame.depth_m.At(5, 384), 6.0f);
  options.seed = 2;
  EXPECT_NE(MakeSyntheticRgbd(options).rgb_linear.pixels, frame.rgb_linear.pixels);
  options.near_depth_m = 2.0;
  EXPECT_THROW(MakeSyntheticRgbd(options), Error);
}

}  // namespace
}  // namespace codedvo
