// codedvo train and codedvo predict through the binary: a run folder's files from a coded
// sequence, predictions that the evaluator and the odometry read, the command-line and data
// errors with their exit status; and, in a build without libtorch, the message that says so.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

const std::string kBank =
    " --bank '" + std::string(CODEDVO_SHARED_DIR) + "/reference/codedvo/phasecam-psfs-27.npy'";

// A one-frame 64x48 sequence folder with its coded folder.
fs::path CodedSequence(const fs::path& dir) {
  const fs::path seq = dir / "seq";
  EXPECT_EQ(RunCli("example --out '" + seq.string() + "' --width 64 --height 48").status, 0);
  EXPECT_EQ(RunCli("code --dataset '" + seq.string() + "' --quiet" + kBank).status, 0);
  return seq;
}

std::string Quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

#if CODEDVO_WITH_TORCH

TEST(DepthNetCli, TrainsARunAndPredictsDepthTheOtherStagesRead) {
  testing::TempDir dir;
  const fs::path seq = CodedSequence(dir.path()), run = dir.path() / "coded-dw";
  const testing::CliResult train =
      RunCli("train --data " + Quoted(seq) + " --val " + Quoted(seq) + " --out " + Quoted(run) +
             " --width 2 --epochs 2 --batch 1 --seed 4 --threads 1");
  ASSERT_EQ(train.status, 0) << train.output;
  EXPECT_NE(train.output.find("train: epoch 2/2: loss "), std::string::npos) << train.output;
  EXPECT_NE(train.output.find("; val l1 "), std::string::npos);
  for (const char* file : {"config.json", "log.csv", "last.pt", "best.pt", "train.json"})
    EXPECT_TRUE(fs::exists(run / file)) << file;
  const std::string log = ReadTextFile(run / "log.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 3) << log;
  EXPECT_NE(ReadTextFile(run / "config.json").find("\"normalisation\": \"weights\""),
            std::string::npos);

  const testing::CliResult predict =
      RunCli("predict --model " + Quoted(run / "best.pt") + " --in " + Quoted(seq) + " --quiet");
  ASSERT_EQ(predict.status, 0) << predict.output;
  const fs::path pred = seq / "pred_depth_coded-dw";
  const Image exr = ReadDepth(pred / "000000.exr", 1.0);
  const Image png = ReadDepth(pred / "000000.png", 5000.0);
  EXPECT_EQ(exr.width, 64);
  EXPECT_EQ(exr.height, 48);
  EXPECT_NEAR(png.At(10, 10), exr.At(10, 10), 1e-4);
  EXPECT_TRUE(fs::exists(seq / "pred_depth_coded-dw.json"));
  EXPECT_EQ(RunCli("eval depth --gt " + Quoted(seq) + " --pred " + Quoted(pred)).status, 0);
  EXPECT_EQ(RunCli("odometry --seq " + Quoted(seq) + " --depth " + Quoted(pred) + " --out " +
                   Quoted(dir.path() / "t.txt") + " --quiet")
                .status,
            0);

  // --resume continues to more epochs, and takes no other training flag.
  EXPECT_EQ(RunCli("train --resume --out " + Quoted(run) + " --epochs 3 --quiet").status, 0);
  const std::string resumed = ReadTextFile(run / "log.csv");
  EXPECT_EQ(resumed.substr(0, log.size()), log);
  EXPECT_NE(resumed.find("\n3,"), std::string::npos);
  const testing::CliResult lr = RunCli("train --resume --out " + Quoted(run) + " --lr 1");
  EXPECT_EQ(lr.status, 2);
  EXPECT_NE(lr.output.find("codedvo: error: --lr: --resume continues with the run's config.json"),
            std::string::npos)
      << lr.output;
}

TEST(DepthNetCli, BadInputIsOneLineWithTheExitStatus) {
  testing::TempDir dir;
  const fs::path seq = CodedSequence(dir.path()), run = dir.path() / "run";
  fs::create_directories(dir.path() / "empty");
  struct Case {
    std::string args;
    int status;
    std::string message;
  } cases[] = {
      {"train --out " + Quoted(run), 2, "--data: at least one training folder is required"},
      {"train --data " + Quoted(dir.path() / "empty") + " --out " + Quoted(run), 1,
       (dir.path() / "empty").string()},
      {"train --data " + Quoted(seq) + " --out " + Quoted(run) + " --size 64x4", 2,
       "--size: training options: size must be 0 0 (no crop) or two sides of at least 16"},
      {"train --data " + Quoted(seq) + " --out " + Quoted(run) + " --size 80x40", 1,
       "frames are 64x48, smaller than --size 80x40"},
      {"train --data " + Quoted(seq) + " --out " + Quoted(run) + " --size 80", 2,
       "--size: '80' is not a size WxH"},
      {"train --data " + Quoted(seq) + " --out " + Quoted(run) + " --width 0", 2,
       "--width: unet options: width must be in [1, 256], got 0"},
      {"train --data " + Quoted(seq) + " --out " + Quoted(run) + " --coded-folder X", 2,
       "--coded-folder: training options: coded_folder 'X' is not of the form"},
      {"predict --model " + Quoted(seq / "camera.json") + " --in " + Quoted(seq), 1,
       "camera.json: cannot read the model"},
      {"predict --model " + Quoted(dir.path() / "none.pt") + " --in " + Quoted(seq), 1,
       "none.pt: model file not found"},
  };
  for (const Case& c : cases) {
    const testing::CliResult r = RunCli(c.args);
    EXPECT_EQ(r.status, c.status) << c.args << "\n" << r.output;
    EXPECT_EQ(r.output.rfind("codedvo: error: ", 0), 0u) << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  }
  EXPECT_FALSE(fs::exists(run / "last.pt"));
  // A missing coded image stops training before its first step, naming the file.
  fs::remove(seq / "Codedphasecam-27Linear" / "000000.png");
  const testing::CliResult missing =
      RunCli("train --data " + Quoted(seq) + " --out " + Quoted(run));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find("000000.png: the frame's coded image is missing"),
            std::string::npos)
      << missing.output;
}

#else

TEST(DepthNetCli, ABuildWithoutLibtorchSaysSo) {
  testing::TempDir dir;
  const fs::path seq = CodedSequence(dir.path());
  for (const std::string& args :
       {"train --data " + Quoted(seq) + " --out " + Quoted(dir.path() / "run"),
        "predict --model " + Quoted(dir.path() / "m.pt") + " --in " + Quoted(seq)}) {
    const testing::CliResult r = RunCli(args);
    EXPECT_EQ(r.status, 1) << args;
    EXPECT_NE(r.output.find("this codedvo was built without libtorch (CODEDVO_WITH_TORCH=OFF); "
                            "install libtorch-dev and configure with -DCODEDVO_WITH_TORCH=ON"),
              std::string::npos)
        << r.output;
  }
}

#endif

}  // namespace
}  // namespace codedvo
