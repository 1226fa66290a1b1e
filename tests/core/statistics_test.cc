// core/statistics.h: the median of odd and even counts, unsorted input, and the error on none.
#include "core/statistics.h"

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace codedvo {
namespace {

TEST(Statistics, MedianIsTheMiddleValueOrTheMeanOfTheMiddleTwo) {
  EXPECT_DOUBLE_EQ(Median({3.0}), 3.0);
  EXPECT_DOUBLE_EQ(Median({5.0, 1.0, 4.0}), 4.0);
  EXPECT_DOUBLE_EQ(Median({0.4, 0.1, 0.3, 0.2}), 0.25);
  EXPECT_DOUBLE_EQ(Median({0.017, 0.5, 0.016, 0.9, 0.018}), 0.018);  // Outliers do not move it.
  EXPECT_EQ(testing::ErrorOf([] { Median({}); }), "median of no values");
}

}  // namespace
}  // namespace codedvo
