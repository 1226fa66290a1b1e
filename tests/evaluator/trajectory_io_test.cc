// TUM trajectory I/O: strict parsing with file:line errors, bit-identical round trip, and
// nanosecond timestamps.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "core/error.h"
#include "core/trajectory.h"

namespace codedvo {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseTumTrajectory(text, "traj.txt");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TumTrajectory, ParsesSpacesCommasAndComments) {
  const Trajectory t = ParseTumTrajectory(
      "# header\n\n1.5 1 2 3 0 0 0 1  # trailing comment\n2.5,4,5,6,0,0,0.7071067811865476,"
      "0.7071067811865476\n3.5, 7, 8, 9, 0, 0, 0, 1\n",
      "traj.txt");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t.poses[0].timestamp_s, 1.5);
  EXPECT_EQ(t.poses[1].translation_m, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(t.poses[1].rotation.z(), 0.7071067811865476);
  EXPECT_EQ(t.poses[2].translation_m.z(), 9);
  // world_from_cam: a 90 degree yaw about z maps the camera x axis to world y.
  const Eigen::Vector3d x_world = t.poses[1].WorldFromCam().linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_world.y(), 1.0, 1e-12);
  EXPECT_FALSE(t.nanoseconds_converted);
}

TEST(TumTrajectory, ErrorsNameFileAndLine) {
  EXPECT_NE(ErrorOf("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n").find("traj.txt:2: expected 8 fields"),
            std::string::npos);
  EXPECT_NE(ErrorOf("1 0 0 0 0 0 0 1\n# c\n2 0 0 x 0 0 0 1\n").find("traj.txt:3: field 4 'x'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("1 0 0 0 0 0 0 nan\n").find("traj.txt:1:"), std::string::npos);
  EXPECT_NE(ErrorOf("1 0 0 0 0 0 0 1.01\n").find("traj.txt:1: quaternion norm 1.01"),
            std::string::npos);
  EXPECT_NE(ErrorOf("1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n")
                .find("traj.txt:2: timestamp 1 is not "
                      "greater than the previous one"),
            std::string::npos);
  EXPECT_NE(ErrorOf("2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n").find("traj.txt:2:"), std::string::npos);
  EXPECT_NE(ErrorOf("1,,0 0 0 0 0 0 1\n").find("traj.txt:1: empty field"), std::string::npos);
  EXPECT_NE(ErrorOf("# nothing\n").find("no poses"), std::string::npos);
  // Within tolerance is accepted.
  EXPECT_EQ(ErrorOf("1 0 0 0 0 0 0 1.0009\n"), "");
}

TEST(TumTrajectory, WriterRoundTripsBitIdentically) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  Trajectory t;
  double stamp = 1305031102.175304;
  for (int i = 0; i < 200; ++i) {
    stamp += 0.01 + 0.02 * std::fabs(u(rng));
    Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
    q.normalize();
    StampedPose p;
    p.timestamp_s = stamp;
    p.translation_m = Eigen::Vector3d(u(rng) * 1e3, u(rng) * 1e-7, u(rng));
    p.rotation = q;
    t.poses.push_back(p);
  }
  const Trajectory back = ParseTumTrajectory(FormatTumTrajectory(t), "mem");
  ASSERT_EQ(back.size(), t.size());
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(std::memcmp(&back.poses[i].timestamp_s, &t.poses[i].timestamp_s, 8), 0);
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(back.poses[i].translation_m[k], t.poses[i].translation_m[k]);
    for (int k = 0; k < 4; ++k)
      EXPECT_EQ(back.poses[i].rotation.coeffs()[k], t.poses[i].rotation.coeffs()[k]);
  }
  // And the text itself is stable.
  EXPECT_EQ(FormatTumTrajectory(back), FormatTumTrajectory(t));
}

TEST(TumTrajectory, NanosecondsAreDetectedAndConvertedExactly) {
  const Trajectory t = ParseTumTrajectory(
      "1403636579763555584 0 0 0 0 0 0 1\n1403636579813555456 0 0 0 0 0 0 1\n", "ns.txt");
  EXPECT_TRUE(t.nanoseconds_converted);
  EXPECT_DOUBLE_EQ(t.poses[0].timestamp_s, 1403636579.763555584);
  EXPECT_NEAR(t.poses[1].timestamp_s - t.poses[0].timestamp_s, 0.049999872, 1e-6);
  // Mixed units and refusing conversion are errors.
  EXPECT_NE(ErrorOf("1403636579763555584 0 0 0 0 0 0 1\n1403636580.1 0 0 0 0 0 0 1\n")
                .find("traj.txt:2: timestamp 1403636580.1 mixes nanoseconds and seconds"),
            std::string::npos);
  TumReadOptions strict;
  strict.convert_nanoseconds = false;
  EXPECT_THROW(ParseTumTrajectory("1403636579763555584 0 0 0 0 0 0 1\n", "x", strict), Error);
}

}  // namespace
}  // namespace codedvo
