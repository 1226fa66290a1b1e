// Timestamp association (associate.py semantics): jitter, dropped poses, different rates,
// one-to-one, offset, and the zero-match explanation.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "evaluator/association.h"
#include "evaluator/trajectory_metrics.h"

namespace codedvo {
namespace {

std::vector<double> Stamps(int n, double start, double rate_hz) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i)
    t.push_back(start + i / rate_hz);
  return t;
}

TEST(Association, JitterWithinMaxDiffMatchesEveryPose) {
  const std::vector<double> ref = Stamps(100, 50.0, 30.0);
  std::vector<double> est = ref;
  for (size_t i = 0; i < est.size(); ++i)
    est[i] += 0.008 * std::sin(1.3 * i);  // Up to 8 ms jitter.
  const auto pairs = AssociateTimestamps(ref, est, AssociationOptions{});
  ASSERT_EQ(pairs.size(), 100u);
  for (size_t i = 0; i < pairs.size(); ++i)
    EXPECT_EQ(pairs[i], std::make_pair(int(i), int(i)));
}

TEST(Association, DroppedPosesAreUnmatchedNotMisPaired) {
  const std::vector<double> ref = Stamps(30, 0.0, 30.0);
  std::vector<double> est;
  for (int i = 0; i < 30; ++i) {
    if (i % 5 != 2) est.push_back(ref[i] + 0.001);
  }
  const AssociationOptions options;
  const auto pairs = AssociateTimestamps(ref, est, options);
  ASSERT_EQ(pairs.size(), 24u);
  for (const auto& [a, b] : pairs)
    EXPECT_NEAR(ref[a], est[b], 0.0011);
  const AssociationReport r = ReportAssociation(ref, est, pairs, options);
  EXPECT_EQ(r.ref_unmatched, 6);
  EXPECT_EQ(r.est_unmatched, 0);
  EXPECT_DOUBLE_EQ(r.ref_coverage, 1.0);
  EXPECT_NEAR(r.max_abs_diff_s, 0.001, 1e-9);
}

TEST(Association, DifferentRatesAreOneToOneNearestFirst) {
  // Ground truth at 100 Hz, estimate at 30 Hz: each estimate takes its nearest reference.
  const std::vector<double> ref = Stamps(300, 0.0, 100.0);
  const std::vector<double> est = Stamps(90, 0.0, 30.0);
  const auto pairs = AssociateTimestamps(ref, est, AssociationOptions{});
  ASSERT_EQ(pairs.size(), 90u);
  std::vector<int> used(ref.size(), 0);
  for (const auto& [a, b] : pairs) {
    EXPECT_EQ(a, static_cast<int>(std::lround(est[b] * 100.0)));
    EXPECT_EQ(used[a]++, 0);
  }
  // One-to-one: two estimates near one reference pose; the nearer wins, the other takes the
  // next-nearest free reference only if within max_diff.
  const auto tight = AssociateTimestamps({1.0, 2.0}, {0.995, 1.001}, {0.01, 0.0});
  ASSERT_EQ(tight.size(), 1u);
  EXPECT_EQ(tight[0], std::make_pair(0, 1));
}

TEST(Association, OffsetShiftsTheEstimateAndPartialCoverageIsReported) {
  const std::vector<double> ref = Stamps(100, 0.0, 10.0);   // 0 .. 9.9 s
  const std::vector<double> est = Stamps(50, 100.0, 10.0);  // 100 .. 104.9 s
  const AssociationOptions options{0.02, -100.0};
  const auto pairs = AssociateTimestamps(ref, est, options);
  ASSERT_EQ(pairs.size(), 50u);
  const AssociationReport r = ReportAssociation(ref, est, pairs, options);
  EXPECT_NEAR(r.ref_coverage, 4.9 / 9.9, 1e-12);
  EXPECT_EQ(r.ref_unmatched, 50);
}

TEST(Association, ZeroMatchesIsAnErrorThatSaysWhy) {
  Trajectory gt, est;
  gt.source = "gt.txt";
  est.source = "est.txt";
  for (int i = 0; i < 5; ++i) {
    StampedPose p;
    p.timestamp_s = 1305031102.0 + i;
    gt.poses.push_back(p);
    p.timestamp_s = i;
    est.poses.push_back(p);
  }
  try {
    ComputeAte(gt, est, AteOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no timestamps of est.txt match gt.txt within max_diff_s 0.02 s"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("do not overlap"), std::string::npos) << what;
    EXPECT_NE(what.find("different time units"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace codedvo
