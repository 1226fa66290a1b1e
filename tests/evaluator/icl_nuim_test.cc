// ICL-NUIM: a synthetic sequence stored the ICL way (depth-first associations.txt, frame-index
// timestamps, reflected ground truth without frame 0, depth x5000) scores the same as the plain
// one after the fix, and much worse without it.
#include <gtest/gtest.h>

#include <cmath>

#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "evaluator/datasets.h"
#include "evaluator/trajectory_metrics.h"
#include "tests/core/test_dir.h"

namespace codedvo {
namespace {

// A non-planar path (mirroring a planar path about y would be undone by a rotation).
Trajectory Plain(int n, int first) {
  Trajectory t;
  for (int i = first; i < n; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = (Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(0.02 * i, Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
    pose.translation() =
        Eigen::Vector3d(std::sin(0.1 * i), 0.5 + 0.4 * std::sin(0.13 * i), 0.03 * i);
    t.poses.push_back(MakeStampedPose(static_cast<double>(i), pose));
  }
  return t;
}

TEST(IclNuim, ReflectionIsAnInvolutionOnPoses) {
  const Trajectory t = Plain(20, 0);
  const Trajectory back = ReflectIclNuim(ReflectIclNuim(t));
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_LT((back.poses[i].WorldFromCam().matrix() - t.poses[i].WorldFromCam().matrix()).norm(),
              1e-12);
  }
  // t' = S t, R' = S R S.
  const Trajectory r = ReflectIclNuim(t);
  EXPECT_DOUBLE_EQ(r.poses[3].translation_m.y(), -t.poses[3].translation_m.y());
  EXPECT_DOUBLE_EQ(r.poses[3].translation_m.x(), t.poses[3].translation_m.x());
  const Eigen::Matrix3d s = Eigen::Vector3d(1, -1, 1).asDiagonal();
  EXPECT_LT(
      (r.poses[3].WorldFromCam().linear() - s * t.poses[3].WorldFromCam().linear() * s).norm(),
      1e-12);
}

TEST(IclNuim, StoredTheIclWayScoresAsThePlainSequence) {
  testing::TempDir dir;
  const int n = 40;
  // The estimate: the plain trajectory (the frame a VO on fy = +480 images works in) plus a
  // deterministic wobble; frame 0 included, as a VO would output it.
  Trajectory est = Plain(n, 0);
  for (size_t i = 0; i < est.size(); ++i)
    est.poses[i].translation_m += 0.01 * Eigen::Vector3d(std::sin(1.7 * i), std::cos(2.3 * i), 0);
  // Ground truth stored the ICL way: reflected, and lr kt0 has no pose for frame 0.
  const Trajectory plain_gt = Plain(n, 1);
  WriteTumTrajectory(dir / "icl/groundtruth.txt", ReflectIclNuim(plain_gt));
  std::string associations;
  for (int i = 0; i < n; ++i) {
    const std::string s = std::to_string(i);
    associations += s + " depth/" + s + ".png " + s + " rgb/" + s + ".png\n";
    WriteDepth(dir / "icl/depth" / (s + ".png"), Image(4, 3, 1, 1.5f), 5000.0);
    WriteImage(dir / "icl/rgb" / (s + ".png"), Image(4, 3, 3, 0.5f));
  }
  WriteTextFileAtomically(dir / "icl/associations.txt", associations);

  const EvalDataset dataset = OpenEvalDataset(dir / "icl", DatasetKind::kAuto);
  EXPECT_EQ(dataset.kind, DatasetKind::kIclNuim);
  ASSERT_EQ(dataset.listing.frames.size(), static_cast<size_t>(n));
  EXPECT_EQ(dataset.listing.depth_scale, 5000.0);
  EXPECT_EQ(dataset.timestamps_s[7], 7.0);
  EXPECT_TRUE(dataset.reflect_ground_truth);
  EXPECT_EQ(dataset.intrinsics.fy, 480.0);
  EXPECT_EQ(dataset.listing.frames[5].depth.filename(), "5.png");
  EXPECT_EQ(dataset.listing.frames[5].rgb.filename(), "5.png");
  EXPECT_FLOAT_EQ(ReadDepth(dataset.listing.frames[5].depth, dataset.listing.depth_scale).At(1, 1),
                  1.5f);

  const AteResult fixed = ComputeAte(ReadDatasetGroundTruth(dataset), est, AteOptions{});
  const AteResult reference = ComputeAte(plain_gt, est, AteOptions{});
  EXPECT_EQ(fixed.association.matched, n - 1);
  EXPECT_EQ(fixed.association.est_unmatched, 1);  // Frame 0 has no ground truth.
  EXPECT_NEAR(fixed.stats.rmse, reference.stats.rmse, 1e-9);
  EXPECT_LT(fixed.stats.rmse, 0.02);
  // Without the reflection the mirrored trajectory cannot be aligned.
  const AteResult unfixed =
      ComputeAte(ReadTumTrajectory(dir / "icl/groundtruth.txt"), est, AteOptions{});
  EXPECT_GT(unfixed.stats.rmse, 10 * fixed.stats.rmse);
}

TEST(Datasets, TumRgbFirstAndIndexOnlyFolders) {
  testing::TempDir dir;
  // TUM with rgb.txt / depth.txt only: associated as associate.py (nearest within 0.02 s).
  std::string rgb = "# rgb\n", depth = "# depth\n";
  for (int i = 0; i < 5; ++i) {
    const double tr = 1305031102.0 + i / 30.0, td = tr + 0.004;
    char rn[64], dn[64];
    std::snprintf(rn, sizeof(rn), "%.6f", tr);
    std::snprintf(dn, sizeof(dn), "%.6f", td);
    rgb += std::string(rn) + " rgb/" + rn + ".png\n";
    depth += std::string(dn) + " depth/" + dn + ".png\n";
    WriteImage(dir / "tum/rgb" / (std::string(rn) + ".png"), Image(2, 2, 3, 0.5f));
    WriteDepth(dir / "tum/depth" / (std::string(dn) + ".png"), Image(2, 2, 1, 2.0f), 5000.0);
  }
  WriteTextFileAtomically(dir / "tum/rgb.txt", rgb);
  WriteTextFileAtomically(dir / "tum/depth.txt", depth);
  const EvalDataset tum = OpenEvalDataset(dir / "tum", DatasetKind::kAuto);
  EXPECT_EQ(tum.kind, DatasetKind::kTum);
  ASSERT_EQ(tum.listing.frames.size(), 5u);
  EXPECT_NEAR(tum.timestamps_s[2], 1305031102.0 + 2 / 30.0, 1e-6);
  EXPECT_FALSE(tum.reflect_ground_truth);
  // A malformed index names file:line.
  WriteTextFileAtomically(dir / "tum/rgb.txt", "1.0 rgb/a.png extra\n");
  try {
    OpenEvalDataset(dir / "tum", DatasetKind::kAuto);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rgb.txt:1: expected 2 fields"), std::string::npos);
  }
}

// Our sequence folders carry associations.txt (rgb first) for TUM tools; camera.json still makes
// them sequence folders, with the renderer's intrinsics and rgb.txt's timestamps.
TEST(Datasets, SequenceFolderWithCameraJsonAndAssociations) {
  testing::TempDir dir;
  std::string associations;
  for (int i = 0; i < 3; ++i) {
    char stem[16];
    std::snprintf(stem, sizeof(stem), "%06d", i);
    WriteImage(dir / "seq/rgb" / (std::string(stem) + ".png"), Image(2, 2, 3, 0.5f));
    WriteDepth(dir / "seq/depth" / (std::string(stem) + ".exr"), Image(2, 2, 1, 2.0f), 1.0);
    WriteDepth(dir / "seq/depth" / (std::string(stem) + ".png"), Image(2, 2, 1, 2.0f), 5000.0);
    const std::string t = std::to_string(i / 30.0);
    associations += t + " rgb/" + stem + ".png " + t + " depth/" + stem + ".png\n";
  }
  WriteTextFileAtomically(dir / "seq/associations.txt", associations);
  WriteTextFileAtomically(dir / "seq/camera.json",
                          R"({"intrinsics": {"width": 2, "height": 2, "fx": 481.2, "fy": 480,
                               "cx": 319.5, "cy": 239.5, "guard_px": 0}, "frames": 3})");
  const EvalDataset seq = OpenEvalDataset(dir / "seq", DatasetKind::kAuto);
  EXPECT_EQ(seq.kind, DatasetKind::kSequence);
  EXPECT_EQ(seq.listing.layout, "sequence");
  ASSERT_EQ(seq.listing.frames.size(), 3u);
  EXPECT_EQ(seq.listing.frames[2].depth.extension(), ".exr");
  EXPECT_NEAR(seq.timestamps_s[2], 2 / 30.0, 1e-6);
  ASSERT_TRUE(seq.has_intrinsics);
  EXPECT_EQ(seq.intrinsics.fx, 481.2);
  EXPECT_EQ(seq.intrinsics.cy, 239.5);
  EXPECT_FALSE(seq.reflect_ground_truth);
  // Intrinsics that are not numbers are an error naming camera.json.
  WriteTextFileAtomically(dir / "seq/camera.json",
                          R"({"intrinsics": {"width": 2, "height": 2, "fx": "wide", "fy": 480,
                               "cx": 0.5, "cy": 0.5}, "frames": 3})");
  try {
    OpenEvalDataset(dir / "seq", DatasetKind::kAuto);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera.json: intrinsics"), std::string::npos) << e.what();
  }
}

TEST(Datasets, CodedVoFolderWithCodedImages) {
  testing::TempDir dir;
  for (const char* stem : {"000001", "000002"}) {
    WriteImage(dir / "nyu/rgb" / (std::string(stem) + ".png"), Image(2, 2, 3, 0.5f));
    WriteDepth(dir / "nyu/depth" / (std::string(stem) + ".png"), Image(2, 2, 1, 2.0f), 1000.0);
    WriteImage(dir / "nyu/Codedphasecam-27Linear" / (std::string(stem) + ".png"),
               Image(2, 2, 3, 0.4f));
  }
  const EvalDataset nyu = OpenEvalDataset(dir / "nyu", DatasetKind::kAuto);
  EXPECT_EQ(nyu.kind, DatasetKind::kCodedVo);
  EXPECT_EQ(nyu.listing.depth_scale, 1000.0);
  ASSERT_EQ(nyu.coded.size(), 2u);
  EXPECT_EQ(nyu.coded[1].filename(), "000002.png");
  EXPECT_EQ(nyu.timestamps_s[1], 1.0);
}

// Coded folders of any bank size and either model are found (once only -27Linear and
// -27Layered were), linear first; a named folder wins.
TEST(Datasets, FindsCodedFoldersOfAnyBank) {
  testing::TempDir dir;
  for (const char* stem : {"000001", "000002"}) {
    WriteImage(dir / "nyu/rgb" / (std::string(stem) + ".png"), Image(2, 2, 3, 0.5f));
    WriteDepth(dir / "nyu/depth" / (std::string(stem) + ".png"), Image(2, 2, 1, 2.0f), 1000.0);
    WriteImage(dir / "nyu/Codedphasecam-33Layered" / (std::string(stem) + ".png"),
               Image(2, 2, 3, 0.4f));
  }
  EvalDataset nyu = OpenEvalDataset(dir / "nyu", DatasetKind::kAuto);
  EXPECT_EQ(nyu.coded_folder.filename(), "Codedphasecam-33Layered");
  ASSERT_EQ(nyu.coded.size(), 2u);
  EXPECT_EQ(nyu.coded[0], dir / "nyu/Codedphasecam-33Layered/000001.png");
  WriteImage(dir / "nyu/Codedphasecam-9Linear/000002.png", Image(2, 2, 3, 0.4f));
  nyu = OpenEvalDataset(dir / "nyu", DatasetKind::kAuto);
  EXPECT_EQ(nyu.coded_folder.filename(), "Codedphasecam-9Linear");
  EXPECT_TRUE(nyu.coded[0].empty());
  nyu = OpenEvalDataset(dir / "nyu", DatasetKind::kAuto, "Codedphasecam-33Layered");
  EXPECT_EQ(nyu.coded[1].filename(), "000002.png");
  EXPECT_THROW(OpenEvalDataset(dir / "nyu", DatasetKind::kAuto, "Codedphasecam-5Linear"), Error);
  EXPECT_THROW(OpenEvalDataset(dir / "nyu", DatasetKind::kAuto, "coded"), Error);
}

}  // namespace
}  // namespace codedvo
