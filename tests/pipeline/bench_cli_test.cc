// `codedvo bench` from the command line: a tiny config's render and code stages (the run record
// lists every stage, and a second run skips them all); the whole pipeline killed with SIGKILL
// mid-training and run again, which gives the tables of an uninterrupted run; and its bad
// inputs with their exit status.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "tests/test_util.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;
using testing::RunCli;

std::string Q(const fs::path& p) {
  return "'" + p.string() + "'";
}

class BenchCli : public ::testing::Test {
 protected:
  BenchCli()
      : dir_(fs::temp_directory_path() /
             ("codedvo_bench_cli_" +
              std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()))) {
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ~BenchCli() override { fs::remove_all(dir_); }
  fs::path Config(const std::string& text) const {
    std::ofstream(dir_ / "c.json") << text;
    return dir_ / "c.json";
  }
  fs::path dir_;
};

constexpr char kTiny[] =
    R"({"scenes": {"train": ["builtin:livingroom"], "test": ["builtin:corridor"]},
        "render": {"width": 40, "height": 32, "train_frames": 1, "test_frames": 1, "spp": 1},
        "train": {"crop": [32, 32]}})";

TEST_F(BenchCli, RunsTheStagesAndSkipsThemTheSecondTime) {
  const std::string args = "bench --config " + Q(Config(kTiny)) + " --out " + Q(dir_ / "r") +
                           " --threads 2 --until code --shared " + Q(CODEDVO_SHARED_DIR);
  const auto first = RunCli(args);
  ASSERT_EQ(first.status, 0) << first.output;
  const auto second = RunCli(args);
  ASSERT_EQ(second.status, 0) << second.output;
  const nlohmann::json run = nlohmann::json::parse(std::ifstream(dir_ / "r/run.json"));
  ASSERT_EQ(run["stats"]["stages"].size(), 4u);
  for (const auto& s : run["stats"]["stages"])
    EXPECT_TRUE(s["skipped"].get<bool>()) << s.dump();
  EXPECT_EQ(run["info"]["options"]["render"]["width"], 40);
  EXPECT_EQ(run["info"]["options"]["profile"], "quick");
  EXPECT_EQ(run["info"]["options"]["until"], "code");
  EXPECT_GE(run["stats"]["machine"]["cores"].get<int>(), 1);
  EXPECT_GT(run["stats"]["peak_memory_mb"].get<double>(), 0.0);
  EXPECT_NE(second.output.find("skipped"), std::string::npos);
}

// The depth net's libtorch module beside the CLI, as DepthNetModule looks for it.
bool ModuleBuilt() {
  return fs::exists(fs::path(CODEDVO_CLI).parent_path().parent_path() /
                    "lib/codedvo/codedvo_depthnet_module.so");
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Training long enough (several epochs of a few hundred milliseconds) to be killed midway.
constexpr char kTinyFull[] =
    R"({"scenes": {"train": ["builtin:livingroom"], "test": ["builtin:corridor"]},
        "render": {"width": 64, "height": 48, "train_frames": 4, "test_frames": 6, "spp": 1},
        "train": {"width": 16, "epochs": 3, "batch": 1, "crop": [32, 32]},
        "track": {"trials": 2, "orbslam2": ""}})";

TEST_F(BenchCli, AKilledRunResumesToTheTablesOfAnUninterruptedOne) {
  const std::string common = "bench --config " + Q(Config(kTinyFull)) + " --threads 2 --quiet" +
                             " --shared " + Q(CODEDVO_SHARED_DIR) + " --out ";
  if (!ModuleBuilt()) {
    const auto r = RunCli(common + Q(dir_ / "r"));
    EXPECT_EQ(r.status, 1);
    EXPECT_NE(r.output.find("CODEDVO_WITH_TORCH"), std::string::npos) << r.output;
    GTEST_SKIP() << "this build has no libtorch: checked only the error";
  }
  const auto whole = RunCli(common + Q(dir_ / "whole"));
  ASSERT_EQ(whole.status, 0) << whole.output;
  // Killed once coded_l1's first epoch is saved, in its second epoch.
  const fs::path killed = dir_ / "killed";
  const std::string script = std::string(CODEDVO_CLI) + " " + common + Q(killed) +
                             " >/dev/null 2>&1 & pid=$!; while [ ! -e " +
                             Q(killed / "nets/coded_l1/last.pt") +
                             " ] && kill -0 $pid 2>/dev/null; do sleep 0.01; done; kill -9 $pid";
  std::ofstream(dir_ / "kill.sh") << script << "\n";
  ASSERT_EQ(std::system(("sh " + Q(dir_ / "kill.sh")).c_str()), 0);
  EXPECT_TRUE(fs::exists(killed / "stages/train/aif_ldw.json"));
  EXPECT_FALSE(fs::exists(killed / "stages/train/coded_l1.json")) << "killed after the stage";
  EXPECT_FALSE(fs::exists(killed / "tables.md"));
  const auto resumed = RunCli(common + Q(killed));
  ASSERT_EQ(resumed.status, 0) << resumed.output;
  EXPECT_EQ(ReadFile(killed / "tables.md"), ReadFile(dir_ / "whole/tables.md"));
  EXPECT_EQ(ReadFile(killed / "results.csv"), ReadFile(dir_ / "whole/results.csv"));
  const nlohmann::json run = nlohmann::json::parse(std::ifstream(killed / "run.json"));
  EXPECT_TRUE(run["stats"]["stages"][4]["skipped"].get<bool>());        // train/aif_ldw.
  EXPECT_FALSE(run["stats"]["stages"][5]["skipped"].get<bool>());       // train/coded_l1.
  EXPECT_EQ(run["stats"]["stages"][5]["stats"]["epochs_this_run"], 2);  // Resumed at epoch 2.
}

TEST_F(BenchCli, BadInputsNameTheProblem) {
  const auto unknown =
      RunCli("bench --config " + Q(Config(R"({"render": {"sp": 4}})")) + " --out " + Q(dir_ / "r"));
  EXPECT_EQ(unknown.status, 1);
  EXPECT_NE(unknown.output.find("render.sp"), std::string::npos) << unknown.output;
  const auto missing =
      RunCli("bench --config " + Q(dir_ / "none.json") + " --out " + Q(dir_ / "r"));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find("none.json"), std::string::npos) << missing.output;
  const auto bank =
      RunCli("bench --config " + Q(Config(R"({"code": {"bank": "/no/such/bank.npy"}})")) +
             " --out " + Q(dir_ / "r"));
  EXPECT_EQ(bank.status, 1);
  EXPECT_NE(bank.output.find("/no/such/bank.npy"), std::string::npos) << bank.output;
  EXPECT_EQ(RunCli("bench --profile fast --out " + Q(dir_ / "r")).status, 2);
  EXPECT_EQ(RunCli("bench").status, 2);
}

}  // namespace
}  // namespace codedvo
