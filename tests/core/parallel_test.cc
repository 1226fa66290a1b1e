#include "core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace codedvo {
namespace {

TEST(ParallelFor, VisitsEveryIndexOnce) {
  std::vector<std::atomic<int>> hits(1000);
  ParallelFor(1000, 3, [&](int i, int thread) {
    EXPECT_LT(thread, 3);
    hits[i]++;
  });
  for (auto& h : hits)
    EXPECT_EQ(h.load(), 1);
}

TEST(ParallelFor, RethrowsTheFirstError) {
  EXPECT_THROW(ParallelFor(100, 2,
                           [](int i, int) {
                             if (i == 17) throw std::runtime_error("boom");
                           }),
               std::runtime_error);
}

}  // namespace
}  // namespace codedvo
