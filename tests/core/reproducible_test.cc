// Reproducible bytes (issue 9, section 5): the same inputs and seed give byte-identical data files
// of every kind, for any thread count. Renders a tiny sequence on 1 and on 2 threads, batch-codes
// each (PNG, and EXR into another folder), writes a PSF bank twice, and compares every data file
// byte for byte, as cmp would. Run records (*.json other than camera.json) hold times and the
// thread count, so only they may differ.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;

const std::string kBank =
    std::string(" --bank ") + CODEDVO_SHARED_DIR + "/reference/codedvo/phasecam-psfs-27.npy";
const std::string kFisher =
    std::string(CODEDVO_SHARED_DIR) + "/reference/phasecam3d/FisherMask_HeightMap.txt";

// The data files under root (relative paths, sorted): every regular file but the run records.
std::vector<fs::path> DataFiles(const fs::path& root) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const fs::path& p = entry.path();
    if (p.extension() == ".json" && p.filename() != "camera.json") continue;
    files.push_back(fs::relative(p, root));
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Expects the same data files under a and b, byte for byte, and at least min_files of them.
void ExpectSameBytes(const fs::path& a, const fs::path& b, size_t min_files) {
  const std::vector<fs::path> files = DataFiles(a);
  ASSERT_EQ(files, DataFiles(b));
  EXPECT_GE(files.size(), min_files);
  for (const fs::path& f : files) {
    const std::string bytes_a = ReadTextFile(a / f);
    EXPECT_FALSE(bytes_a.empty()) << f;
    EXPECT_TRUE(bytes_a == ReadTextFile(b / f)) << f << " differs between " << a << " and " << b;
  }
}

void RunOk(const std::string& args) {
  const testing::CliResult r = testing::RunCli(args);
  ASSERT_EQ(r.status, 0) << args << "\n" << r.output;
}

TEST(ReproducibleBytes, RenderAndBatchCodeOnOneAndTwoThreads) {
  testing::TempDir dir;
  const std::string render =
      "render --scene builtin:livingroom --trajectory builtin:handheld --frames 2 --spp 2 "
      "--width 24 --height 16 --fx 20 --fy 20 --cx 11.5 --cy 7.5 --guard 2 --quiet";
  for (const char* threads : {"1", "2"}) {
    const std::string seq = (dir / ("seq" + std::string(threads))).string();
    RunOk(render + " --threads " + threads + " --out " + seq);
    RunOk("code --dataset " + seq + " --model layered --threads " + threads + " --quiet" + kBank);
    RunOk("code --dataset " + seq + " --model linear --format exr --out-dir " + seq + "-exr" +
          " --noise poisson-gaussian --seed 7 --threads " + threads + " --quiet" + kBank);
  }
  // rgb, linear, depth, layers and the coded folder, 2 frames each, plus the index files.
  ExpectSameBytes(dir / "seq1", dir / "seq2", 5 * 2 + 4);
  ASSERT_TRUE(fs::exists(dir / "seq1/Codedphasecam-27Layered/000001.png"));
  ExpectSameBytes(dir / "seq1-exr", dir / "seq2-exr", 2);
  ASSERT_TRUE(fs::exists(dir / "seq1-exr/Codedphasecam-27Linear/000001.exr"));
}

TEST(ReproducibleBytes, PsfBankFilesAreTheSameEveryRun) {
  testing::TempDir dir;
  for (const char* run : {"a", "b"}) {
    const fs::path out = dir / run;
    RunOk("psf --height-map " + kFisher + " --out " + (out / "bank.exr").string() + " --npy " +
          (out / "bank.npy").string() + " --sheet " + (out / "sheet.png").string());
  }
  ExpectSameBytes(dir / "a", dir / "b", 3);
}

}  // namespace
}  // namespace codedvo
