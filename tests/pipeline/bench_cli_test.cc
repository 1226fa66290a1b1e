// `codedvo bench` from the command line: a tiny config end to end (the run record lists every
// stage, and a second run skips them all), and its bad inputs with their exit status.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
        "render": {"width": 40, "height": 32, "train_frames": 1, "test_frames": 1, "spp": 1}})";

TEST_F(BenchCli, RunsTheStagesAndSkipsThemTheSecondTime) {
  const std::string args = "bench --config " + Q(Config(kTiny)) + " --out " + Q(dir_ / "r") +
                           " --threads 2 --shared " + Q(CODEDVO_SHARED_DIR);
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
  EXPECT_GE(run["stats"]["machine"]["cores"].get<int>(), 1);
  EXPECT_GT(run["stats"]["peak_memory_mb"].get<double>(), 0.0);
  EXPECT_NE(second.output.find("skipped"), std::string::npos);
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
