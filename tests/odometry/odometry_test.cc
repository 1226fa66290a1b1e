// The built-in odometry (odometry/odometry.h) on a ray-cast textured room with known motion:
// accuracy, pure rotation, depth outliers, determinism and bad input; and the unsharp mask
// (odometry/unsharp_mask.h) against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include <unistd.h>

#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "odometry/depth_filter.h"
#include "odometry/odometry.h"
#include "odometry/unsharp_mask.h"
#include "tests/core/test_dir.h"
#include "tests/odometry/synthetic_room.h"

namespace codedvo::odometry {
namespace {

namespace fs = std::filesystem;
using testing::SmallIntrinsics;
using testing::WriteRoomSequence;

constexpr double kDegree = 3.14159265358979 / 180.0;

// 20 poses: a walk along x and z with a slow pan, starting 0.5 m off the room's centre.
std::vector<Eigen::Isometry3d> WalkPoses(double step_m, double pan_deg) {
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 20; ++i) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = (Eigen::AngleAxisd(i * pan_deg * kDegree, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(0.3 * i * kDegree, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(0.5 * step_m * i, 0.1 + 0.2 * step_m * i, -0.5 + step_m * i);
    poses.push_back(t);
  }
  return poses;
}

double MaxTranslationError(const OdometryResult& r, const std::vector<Eigen::Isometry3d>& gt) {
  double worst = 0;
  for (size_t i = 0; i < gt.size(); ++i)
    worst = std::max(
        worst, (r.trajectory.poses[i].WorldFromCam().translation() - gt[i].translation()).norm());
  return worst;
}

// The RMS of the translation errors without alignment: an upper bound of the ATE (which aligns
// the estimate first), since the first pose is given.
double RmsTranslationError(const OdometryResult& r, const std::vector<Eigen::Isometry3d>& gt) {
  double sum = 0;
  for (size_t i = 0; i < gt.size(); ++i)
    sum += (r.trajectory.poses[i].WorldFromCam().translation() - gt[i].translation()).squaredNorm();
  return std::sqrt(sum / gt.size());
}

double MaxRotationErrorDeg(const OdometryResult& r, const std::vector<Eigen::Isometry3d>& gt) {
  double worst = 0;
  for (size_t i = 0; i < gt.size(); ++i) {
    const Eigen::Matrix3d d =
        r.trajectory.poses[i].WorldFromCam().linear().transpose() * gt[i].linear();
    worst = std::max(worst, Eigen::AngleAxisd(d).angle() / kDegree);
  }
  return worst;
}

OdometryOptions Options(DenseMethod method) {
  OdometryOptions o;
  o.backend = Backend::kDense;
  o.dense.method = method;
  o.threads = 1;
  return o;
}

// The orb backend runs at 640x480: at 160x120 its coarse levels are smaller than ORB's
// 31-pixel patch, and at 320x240 FAST corners of the smooth room texture are too coarse to
// localise a pose within 1 cm.
OdometryOptions OrbOptionsFor(int threads) {
  OdometryOptions o;
  o.backend = Backend::kOrb;
  o.threads = threads;
  return o;
}

class OdometryTest : public ::testing::Test {
 protected:
  codedvo::testing::TempDir temp_;
  fs::path dir_ = temp_.path();
};

TEST_F(OdometryTest, KnownMotionWithGroundTruthDepthIsWithinOneCentimetre) {
  const auto gt = WalkPoses(0.02, 0.8);
  const auto frames = WriteRoomSequence(dir_, gt, SmallIntrinsics());
  // Not kRgbd: OpenCV's photometric-only RgbdOdometry trades rotation for translation here
  // (1.35 degrees and 14 mm sideways for a 1.5-degree pan, with or without the unsharp mask, at
  // 160x120 and 320x240); its depth term removes that.
  for (DenseMethod m : {DenseMethod::kIcp, DenseMethod::kRgbdIcp}) {
    const OdometryResult r = RunOdometry(frames, SmallIntrinsics(), Options(m), gt[0]);
    EXPECT_EQ(r.frames, 20);
    EXPECT_EQ(r.tracked, 20) << EnumName(kDenseMethodNames, m);
    EXPECT_LT(MaxTranslationError(r, gt), 0.01) << EnumName(kDenseMethodNames, m);
    EXPECT_LT(MaxRotationErrorDeg(r, gt), 0.5) << EnumName(kDenseMethodNames, m);
  }
}

TEST_F(OdometryTest, PureRotationIsTrackedWithinHalfADegree) {
  std::vector<Eigen::Isometry3d> gt;
  for (int i = 0; i < 20; ++i) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(1.5 * i * kDegree, Eigen::Vector3d::UnitY()).toRotationMatrix();
    gt.push_back(t);
  }
  const auto frames = WriteRoomSequence(dir_, gt, SmallIntrinsics());
  const OdometryResult r = RunOdometry(frames, SmallIntrinsics(), Options(DenseMethod::kRgbdIcp));
  EXPECT_EQ(r.tracked, 20);
  EXPECT_LT(MaxRotationErrorDeg(r, gt), 0.5);
  EXPECT_LT(MaxTranslationError(r, gt), 0.01);  // It must not turn the rotation into a walk.
}

TEST_F(OdometryTest, TwentyPercentDepthOutliersDoNotBreakTracking) {
  const auto gt = WalkPoses(0.02, 0.8);
  const auto frames = WriteRoomSequence(dir_, gt, SmallIntrinsics());
  std::mt19937 rng(5);
  for (const FrameFiles& f : frames) {
    Image depth = ReadDepth(f.depth, 1.0);
    for (float& z : depth.pixels)
      if (std::uniform_real_distribution<float>(0, 1)(rng) < 0.2f)
        z = std::uniform_real_distribution<float>(0.2f, 8.0f)(rng);
    WriteDepth(f.depth, depth, 1.0);
  }
  const OdometryResult r =
      RunOdometry(frames, SmallIntrinsics(), Options(DenseMethod::kRgbdIcp), gt[0]);
  EXPECT_EQ(r.tracked, 20);
  EXPECT_EQ(r.losses, 0);
  EXPECT_LT(MaxTranslationError(r, gt), 0.02);
}

TEST_F(OdometryTest, SameInputAndThreadsGiveTheSameTrajectoryBytes) {
  const auto gt = WalkPoses(0.02, 0.8);
  const auto frames = WriteRoomSequence(dir_, gt, SmallIntrinsics());
  for (int threads : {1, 2}) {
    OdometryOptions o = Options(DenseMethod::kRgbdIcp);
    o.threads = threads;
    const std::string a = FormatTumTrajectory(RunOdometry(frames, SmallIntrinsics(), o).trajectory);
    const std::string b = FormatTumTrajectory(RunOdometry(frames, SmallIntrinsics(), o).trajectory);
    EXPECT_EQ(a, b) << threads << " threads";
  }
}

// The orb backend's tests share one 640x480 walk through the room (rendering it is most of
// their time); a test that changes frames works on a copy.
class OrbOdometryTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("codedvo-orb-walk-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    gt_ = WalkPoses(0.02, 0.8);
    frames_ = WriteRoomSequence(dir_ / "walk", gt_, Camera());
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static Intrinsics Camera() { return testing::RoomIntrinsics(640); }

  // The walk copied to a folder of its own, for a test to change.
  std::vector<FrameFiles> CopyOfWalk() const {
    const fs::path copy = temp_.path() / "walk";
    fs::copy(dir_ / "walk", copy, fs::copy_options::recursive);
    std::vector<FrameFiles> frames = frames_;
    for (FrameFiles& f : frames) {
      f.rgb = copy / "rgb" / f.rgb.filename();
      f.depth = copy / "depth" / f.depth.filename();
    }
    return frames;
  }

  static inline fs::path dir_;
  static inline std::vector<Eigen::Isometry3d> gt_;
  static inline std::vector<FrameFiles> frames_;
  codedvo::testing::TempDir temp_;
};

// The orb backend with ground-truth depth: every frame tracked, an RMS position error (an upper
// bound of the ATE) under 1 cm and every rotation within 0.5 degrees, on unsharp-masked frames
// as the CLI runs it.
TEST_F(OrbOdometryTest, KnownMotionWithGroundTruthDepthIsWithinOneCentimetre) {
  const OdometryResult r = RunOdometry(frames_, Camera(), OrbOptionsFor(1), gt_[0]);
  EXPECT_EQ(r.frames, 20);
  EXPECT_EQ(r.tracked, 20);
  EXPECT_EQ(r.losses, 0);
  EXPECT_GE(r.keyframes, 2);
  EXPECT_LT(RmsTranslationError(r, gt_), 0.01);
  EXPECT_LT(MaxTranslationError(r, gt_), 0.02);
  EXPECT_LT(MaxRotationErrorDeg(r, gt_), 0.5);
}

TEST_F(OrbOdometryTest, PureRotationIsTrackedWithinHalfADegree) {
  std::vector<Eigen::Isometry3d> gt;
  for (int i = 0; i < 20; ++i) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = Eigen::AngleAxisd(1.5 * i * kDegree, Eigen::Vector3d::UnitY()).toRotationMatrix();
    gt.push_back(t);
  }
  const auto frames = WriteRoomSequence(temp_.path(), gt, Camera());
  const OdometryResult r = RunOdometry(frames, Camera(), OrbOptionsFor(1));
  EXPECT_EQ(r.tracked, 20);
  EXPECT_LT(MaxRotationErrorDeg(r, gt), 0.5);
  EXPECT_LT(RmsTranslationError(r, gt), 0.01);  // It must not turn the rotation into a walk.
}

TEST_F(OrbOdometryTest, TwentyPercentDepthOutliersDoNotBreakTracking) {
  const std::vector<FrameFiles> frames = CopyOfWalk();
  std::mt19937 rng(5);
  for (const FrameFiles& f : frames) {
    Image depth = ReadDepth(f.depth, 1.0);
    for (float& z : depth.pixels)
      if (std::uniform_real_distribution<float>(0, 1)(rng) < 0.2f)
        z = std::uniform_real_distribution<float>(0.2f, 8.0f)(rng);
    WriteDepth(f.depth, depth, 1.0);
  }
  OdometryOptions o = OrbOptionsFor(1);
  o.depth_outlier_deviation = 0;  // The tracker's own robustness, not the depth filter's.
  const OdometryResult r = RunOdometry(frames, Camera(), o, gt_[0]);
  EXPECT_EQ(r.tracked, 20);
  EXPECT_EQ(r.losses, 0);
  EXPECT_LT(RmsTranslationError(r, gt_), 0.02);
}

// The room is 3.5 m deep, beyond the default ThDepth of 3 m: keyframes make points from depth
// only for their 100 closest keypoints, and the others get theirs from matches between
// keyframes. With ThDepth at 8 m every keypoint is close and gets its point from depth.
TEST_F(OrbOdometryTest, FarKeypointsGetPointsFromMatchesBetweenKeyframes) {
  OdometryOptions o = OrbOptionsFor(1);
  const OdometryResult far = RunOdometry(frames_, Camera(), o, gt_[0]);
  EXPECT_GE(far.triangulated_points, 40);
  EXPECT_EQ(far.tracked, 20);
  EXPECT_LT(RmsTranslationError(far, gt_), 0.01);
  o.orb.th_depth_m = 8.0;
  const OdometryResult close = RunOdometry(frames_, Camera(), o, gt_[0]);
  EXPECT_LT(close.triangulated_points, 20);
  EXPECT_EQ(close.tracked, 20);
  EXPECT_LT(RmsTranslationError(close, gt_), 0.01);
}

// One and two threads (the next frame prepared in parallel) give the same bytes, run after run.
TEST_F(OrbOdometryTest, TrajectoryBytesDoNotDependOnThreads) {
  const Intrinsics k = Camera();
  const std::string one = FormatTumTrajectory(RunOdometry(frames_, k, OrbOptionsFor(1)).trajectory);
  EXPECT_EQ(one, FormatTumTrajectory(RunOdometry(frames_, k, OrbOptionsFor(1)).trajectory));
  EXPECT_EQ(one, FormatTumTrajectory(RunOdometry(frames_, k, OrbOptionsFor(2)).trajectory));
}

// A blank grey frame (no features) loses tracking: the loss is counted, that frame keeps the
// constant-velocity pose, and the map restarts from the next frame's depth, so the trajectory
// goes on close to the truth.
TEST_F(OrbOdometryTest, LossIsCountedAndTrackingRestarts) {
  const std::vector<FrameFiles> frames = CopyOfWalk();
  WriteImage(frames[10].rgb, Image(Camera().width, Camera().height, 3, 0.5f));
  const OdometryResult r = RunOdometry(frames, Camera(), OrbOptionsFor(1), gt_[0]);
  EXPECT_EQ(r.frames, 20);
  EXPECT_GE(r.losses, 1);
  EXPECT_LE(r.losses, 2);
  EXPECT_EQ(r.tracked + r.losses, 20);
  EXPECT_LT(RmsTranslationError(r, gt_), 0.03);
  EXPECT_LT(MaxRotationErrorDeg(r, gt_), 1.0);
}

// Frames of random noise (no two alike) over valid depth: each one starts a map that the next
// cannot match, so the tracker is lost and restarts on every frame, keeping its pose. Started
// from a rotation a little off SO(3) (1e-10, as a pose from a rounded quaternion but larger),
// the poses stay where they began; composing that rotation with its own inverse frame after
// frame once grew the error threefold per frame, to infinities and NaN in 48 frames.
TEST_F(OrbOdometryTest, ATrackerLostOnEveryFrameStaysWhereItWasAndFinite) {
  const std::vector<FrameFiles> frames = CopyOfWalk();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> grey(0.0f, 1.0f);
  for (size_t i = 1; i < frames.size(); ++i) {
    Image noise(Camera().width, Camera().height, 3);
    for (float& v : noise.pixels)
      v = grey(rng);
    WriteImage(frames[i].rgb, noise);
  }
  Eigen::Isometry3d start = gt_[0];
  start.linear() *= 1.0 + 1e-10;
  const OdometryResult r = RunOdometry(frames, Camera(), OrbOptionsFor(1), start);
  EXPECT_EQ(r.frames, 20);
  EXPECT_GE(r.losses, 15);
  ASSERT_EQ(r.trajectory.poses.size(), 20u);
  for (const auto& pose : r.trajectory.poses) {
    const Eigen::Isometry3d world_from_cam = pose.WorldFromCam();
    ASSERT_TRUE(world_from_cam.matrix().allFinite());
    EXPECT_LT((world_from_cam.translation() - gt_[0].translation()).norm(), 1e-6);
  }
}

// Each bad input is one Error whose message names the file and the problem.
void ExpectError(const std::vector<FrameFiles>& frames, const std::string& file,
                 const std::string& problem) {
  try {
    RunOdometry(frames, SmallIntrinsics(), Options(DenseMethod::kRgbd));
    ADD_FAILURE() << "no error for " << problem;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST_F(OdometryTest, BadFramesNameTheFileAndTheProblem) {
  const auto gt = WalkPoses(0.02, 0.8);
  auto frames = WriteRoomSequence(dir_, {gt[0], gt[1], gt[2]}, SmallIntrinsics());
  fs::remove(frames[1].rgb);
  ExpectError(frames, frames[1].rgb.string(), "");
  frames = WriteRoomSequence(dir_, {gt[0], gt[1], gt[2]}, SmallIntrinsics());
  WriteDepth(frames[2].depth, Image(80, 60, 1, 1.0f), 1.0);
  ExpectError(frames, frames[2].depth.string(), "depth is 80x60 but its colour image");
  WriteDepth(frames[2].depth, Image(160, 120, 1, 0.0f), 1.0);
  ExpectError(frames, frames[2].depth.string(), "no valid depth pixel");
  Image nan_depth(160, 120, 1, 1.0f);
  nan_depth.At(3, 4) = std::nanf("");
  WriteDepth(frames[2].depth, nan_depth, 1.0);
  ExpectError(frames, frames[2].depth.string(), "depth at (3, 4) is nan (NaN or negative)");
  WriteImage(frames[0].rgb, Image(80, 60, 3, 0.5f));
  ExpectError(frames, frames[0].rgb.string(), "image is 80x60 but the intrinsics are for 160x120");
}

// A slanted plane with a 0.5 m step and 20 % random outliers: every pixel ends within the filter's
// 5 % tolerance of the surface (next to the step, of one of its two sides; an outlier that fell
// within 5 % of the truth is kept), the mean error is tiny, and valid inliers are untouched, so
// the step stays sharp.
TEST(DepthFilter, RepairsOutliersAndKeepsEdges) {
  Image truth(64, 48, 1);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      truth.At(x, y) = 2.0f + 0.01f * x + (x >= 32 ? 0.5f : 0.0f);
  Image noisy = truth;
  std::mt19937 rng(3);
  int outliers = 0;
  for (float& z : noisy.pixels)
    if (std::uniform_real_distribution<float>(0, 1)(rng) < 0.2f) {
      z = std::uniform_real_distribution<float>(0.2f, 8.0f)(rng);
      ++outliers;
    }
  noisy.At(5, 5) = 0.0f;  // Invalid stays invalid.
  const Image fixed = RejectDepthOutliers(noisy, 0.05);
  EXPECT_GT(outliers, 500);
  double worst = 0, sum = 0;
  int changed_inliers = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x) {
      if (x == 5 && y == 5) continue;
      double error = std::fabs(double{fixed.At(x, y)} - truth.At(x, y)) / truth.At(x, y);
      if (std::abs(x - 31.5) < 3) {  // Within the window of the step: either side will do.
        const double other = truth.At(x, y) + (x >= 32 ? -0.5 : 0.5);
        error = std::min(error, std::fabs(fixed.At(x, y) - other) / other);
      }
      worst = std::max(worst, error);
      sum += error;
      changed_inliers += noisy.At(x, y) == truth.At(x, y) && fixed.At(x, y) != truth.At(x, y);
    }
  EXPECT_LT(worst, 0.052);
  EXPECT_LT(sum / (64 * 48 - 1), 0.002);
  EXPECT_EQ(changed_inliers, 0);
  EXPECT_EQ(fixed.At(5, 5), 0.0f);
  // The per-pixel form (the orb backend's) agrees everywhere, borders included.
  int disagree = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      disagree += RepairedDepthAt(noisy, x, y, 0.05) != fixed.At(x, y);
  EXPECT_EQ(disagree, 0);
}

TEST(UnsharpMask, LightnessOfKnownColours) {
  EXPECT_NEAR(SrgbToLightness(1, 1, 1), 100.0, 1e-3);
  EXPECT_NEAR(SrgbToLightness(0, 0, 0), 0.0, 1e-9);
  // sRGB 0.5 -> linear ((0.5 + 0.055) / 1.055)^2.4 = 0.21404 -> L* = 116 Y^(1/3) - 16 = 53.389.
  EXPECT_NEAR(SrgbToLightness(0.5, 0.5, 0.5), 53.389, 2e-3);
}

// A grey 7 x 7 image of L* = 50 with one pixel of L* = 60 in the middle. With radius 1 the
// window is 5 x 5 and its centre weight (1 / sum_{i=-2..2} e^{-i^2 / 2})^2 = 0.16210, so the
// blurred centre is 50 + 10 x 0.16210 and L' = 60 + 0.8 (60 - 51.6210) = 66.703. A neighbour
// at (1, 0) has weight 0.60653 / 2.48373^2 = 0.09832: L' = 50 + 0.8 (50 - 50.9832) = 49.213.
TEST(UnsharpMask, MatchesTheHandComputedKernel) {
  // Grey sRGB values of L* = 50 and 60 (Y = ((L + 16) / 116)^3, then the sRGB curve).
  const auto grey_of = [](double l) {
    const double y = std::pow((l + 16) / 116, 3);
    return static_cast<float>(y <= 0.0031308 ? 12.92 * y : 1.055 * std::pow(y, 1 / 2.4) - 0.055);
  };
  Image img(7, 7, 3, grey_of(50));
  for (int c = 0; c < 3; ++c)
    img.At(3, 3, c) = grey_of(60);
  const Image out = UnsharpMask(img, UnsharpOptions{});
  const auto l_at = [&](int x, int y) {
    return SrgbToLightness(out.At(x, y, 0), out.At(x, y, 1), out.At(x, y, 2));
  };
  EXPECT_NEAR(l_at(3, 3), 66.703, 0.01);
  EXPECT_NEAR(l_at(4, 3), 49.213, 0.01);
  EXPECT_NEAR(l_at(0, 0), 50.0, 0.01);                  // Outside the window: unchanged.
  EXPECT_NEAR(out.At(3, 3, 0), out.At(3, 3, 2), 1e-4);  // Still grey: a*, b* untouched.
}

// The luma form is the luma of the colour form, code for code, on a textured colour image; with
// amount 0 the mask gives the input back (the conversion tables' error is far below a code).
TEST(UnsharpMask, LumaFormAndIdentityAgreeWithTheColourForm) {
  Image img(64, 48, 3);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c)
        img.At(x, y, c) = ((x * 37 + y * 11 + c * 71 + (x * y) % 29) % 256) / 255.0f;
  const Image colour = UnsharpMask(img, UnsharpOptions{});
  const std::vector<uint8_t> luma = UnsharpLuma(img, UnsharpOptions{});
  ASSERT_EQ(luma.size(), colour.PixelCount());
  int differ = 0;
  for (size_t p = 0; p < luma.size(); ++p)
    differ += luma[p] != LumaCode(&colour.pixels[3 * p]);
  EXPECT_EQ(differ, 0);
  UnsharpOptions none;
  none.amount = 0;
  const Image same = UnsharpMask(img, none);
  double worst = 0;
  for (size_t i = 0; i < img.pixels.size(); ++i)
    worst = std::max(worst, double{std::fabs(same.pixels[i] - img.pixels[i])});
  EXPECT_LT(worst, 1e-4);  // A code is 3.9e-3.
}

TEST(UnsharpMask, BadOptionsNameTheField) {
  UnsharpOptions o;
  o.radius = 0;
  EXPECT_THROW(
      {
        try {
          o.Check();
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos);
          throw;
        }
      },
      Error);
}

}  // namespace
}  // namespace codedvo::odometry
