// The depth net's training samples (evaluator/depthnet/training_data.h): coded and AiF input
// from a CodedVO / NYU folder, the coded folder's choice, and every bad input found before
// training starts, each one error naming the file or folder.
#include "evaluator/depthnet/training_data.h"

#include <gtest/gtest.h>

#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo::depthnet {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

// A CodedVO / NYU folder: rgb/, depth/ (PNG x 1000) and one coded folder, `frames` frames of
// 32x24.
void WriteNyuFolder(const fs::path& root, int frames) {
  for (int i = 0; i < frames; ++i) {
    const std::string stem = std::to_string(10 + i);
    WriteImage(root / "rgb" / (stem + ".png"), Image(32, 24, 3, 0.5f));
    WriteImage(root / "Codedphasecam-27Linear" / (stem + ".png"), Image(32, 24, 3, 0.25f));
    WriteDepth(root / "depth" / (stem + ".png"), Image(32, 24, 1, 1.5f), 1000.0);
  }
}

TEST(TrainingData, CodedAndAifSamplesFromACodedvoFolder) {
  testing::TempDir dir;
  WriteNyuFolder(dir.path(), 3);
  const TrainingSet coded = ListTrainingSet(dir.path(), InputKind::kCoded, "");
  EXPECT_EQ(coded.layout, "codedvo-nyu");
  EXPECT_EQ(coded.image_folder, dir.path() / "Codedphasecam-27Linear");
  ASSERT_EQ(coded.samples.size(), 3u);
  EXPECT_EQ(coded.samples[1].stem, "11");
  EXPECT_EQ(coded.samples[1].image, dir.path() / "Codedphasecam-27Linear/11.png");
  EXPECT_EQ(coded.samples[1].depth, dir.path() / "depth/11.png");
  EXPECT_EQ(coded.samples[1].depth_scale, 1000.0);
  EXPECT_EQ(coded.width, 32);
  EXPECT_EQ(coded.height, 24);
  const TrainingSet aif = ListTrainingSet(dir.path(), InputKind::kAif, "");
  EXPECT_EQ(aif.samples[2].image, dir.path() / "rgb/12.png");
}

TEST(TrainingData, SeveralCodedFoldersNeedANameAndANamedOneIsUsed) {
  testing::TempDir dir;
  WriteNyuFolder(dir.path(), 2);
  for (const char* stem : {"10", "11"})
    WriteImage(dir.path() / "Codedphasecam-27Layered" / (std::string(stem) + ".png"),
               Image(32, 24, 3, 0.75f));
  const std::string error = ErrorOf([&] { ListTrainingSet(dir.path(), InputKind::kCoded, ""); });
  EXPECT_NE(error.find("several coded folders (Codedphasecam-27Linear, Codedphasecam-27Layered)"
                       ": name one with --coded-folder"),
            std::string::npos)
      << error;
  const TrainingSet set = ListTrainingSet(dir.path(), InputKind::kCoded, "Codedphasecam-27Layered");
  EXPECT_EQ(set.samples[0].image, dir.path() / "Codedphasecam-27Layered/10.png");
  EXPECT_NE(ErrorOf([&] {
              ListTrainingSet(dir.path(), InputKind::kCoded, "coded");
            }).find("--coded-folder: 'coded' is not of the form"),
            std::string::npos);
}

TEST(TrainingData, BadInputIsFoundBeforeTraining) {
  struct Case {
    const char* name;
    std::function<void(const fs::path&)> damage;
    std::string message;
  };
  const std::vector<Case> cases = {
      {"missing coded image",
       [](const fs::path& d) { fs::remove(d / "Codedphasecam-27Linear/11.png"); },
       "Codedphasecam-27Linear/11.png: the frame's coded image is missing"},
      {"grey coded image",
       [](const fs::path& d) {
         WriteImage(d / "Codedphasecam-27Linear/11.png", Image(32, 24, 1, 0.5f));
       },
       "11.png: the input image must have 3 channels (RGB), found 1"},
      {"depth of another size",
       [](const fs::path& d) { WriteDepth(d / "depth/11.png", Image(16, 12, 1, 1.0f), 1000); },
       "depth/11.png: depth is 16x12 but its image"},
      {"frame of another size",
       [](const fs::path& d) {
         WriteImage(d / "Codedphasecam-27Linear/11.png", Image(16, 12, 3, 0.5f));
         WriteDepth(d / "depth/11.png", Image(16, 12, 1, 1.0f), 1000);
       },
       "11.png: is 16x12 but the set's first frame is 32x24"},
      {"no coded folder", [](const fs::path& d) { fs::remove_all(d / "Codedphasecam-27Linear"); },
       "no Codedphasecam-* folder"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    testing::TempDir dir;
    WriteNyuFolder(dir.path(), 3);
    c.damage(dir.path());
    const std::string error = ErrorOf([&] { ListTrainingSet(dir.path(), InputKind::kCoded, ""); });
    EXPECT_NE(error.find(c.message), std::string::npos) << error;
    EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  }
  testing::TempDir empty;
  fs::create_directories(empty.path() / "rgb");
  fs::create_directories(empty.path() / "depth");
  EXPECT_NE(ErrorOf([&] {
              ListTrainingSet(empty.path(), InputKind::kAif, "");
            }).find(empty.path().string() + ": no frames found"),
            std::string::npos);
}

}  // namespace
}  // namespace codedvo::depthnet
