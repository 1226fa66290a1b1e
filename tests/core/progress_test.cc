// The progress bar (core/progress.h): what it draws on stderr, and silence when disabled.
#include <gtest/gtest.h>

#include "core/progress.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

TEST(ProgressBar, DrawsCountsAndTheStatusOnTheLastItem) {
  const std::string err = testing::StderrDuring([] {
    ProgressBar bar("odometry", 3, true);
    bar.Advance();
    bar.Advance();
    bar.SetStatus("30.0 fps, 100.0 % tracked");
    bar.Advance();  // done == total: drawn whatever the time since the last draw.
  });
  const size_t last = err.rfind('\r');
  ASSERT_NE(last, std::string::npos) << err;
  const std::string line = err.substr(last);
  EXPECT_NE(line.find("odometry ["), std::string::npos) << line;
  EXPECT_NE(line.find("3/3"), std::string::npos) << line;
  EXPECT_NE(line.find("30.0 fps, 100.0 % tracked"), std::string::npos) << line;
  EXPECT_EQ(err.back(), '\n');  // The destructor ends the line.
}

TEST(ProgressBar, DisabledDrawsNothing) {
  EXPECT_EQ(testing::StderrDuring([] {
              ProgressBar bar("x", 2, false);
              bar.SetStatus("s");
              bar.Advance(2);
            }),
            "");
}

}  // namespace
}  // namespace codedvo
