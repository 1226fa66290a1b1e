// The evaluator's subcommands end to end through the codedvo binary (CODEDVO_CLI): JSON output,
// run records, plots of the right size with content, and every bad input giving a one-line error
// that names the file:line or the problem, a non-zero exit and no output written.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <set>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/trajectory.h"
#include "evaluator/depth_eval.h"
#include "evaluator/plots.h"
#include "evaluator/result_table.h"
#include "evaluator/trajectory_metrics.h"
#include "tests/core/test_dir.h"
#include "tests/option_table_test_util.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

using testing::CliResult;
using testing::ErrorOf;
using testing::RunCli;

std::string Q(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

// Ground truth and a noisy, rigidly moved estimate (30 Hz, 60 poses).
void WriteTrajectories(const testing::TempDir& dir) {
  Trajectory gt, est;
  for (int i = 0; i < 60; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(0.02 * i, Eigen::Vector3d::UnitY()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(std::sin(0.1 * i), 0.2 * std::cos(0.2 * i), 0.05 * i);
    gt.poses.push_back(MakeStampedPose(1000.0 + i / 30.0, pose));
    Eigen::Isometry3d moved = pose;
    moved.translation() +=
        Eigen::Vector3d(1, 2, 3) + 0.01 * Eigen::Vector3d(std::sin(3.1 * i), 0, std::cos(1.9 * i));
    est.poses.push_back(MakeStampedPose(1000.0 + i / 30.0 + 0.002, moved));
  }
  WriteTumTrajectory(dir / "gt.txt", gt);
  WriteTumTrajectory(dir / "est.txt", est);
}

TEST(EvalCli, AteJsonRecordAndTable) {
  testing::TempDir dir;
  WriteTrajectories(dir);
  const CliResult run =
      RunCli("eval ate --gt " + Q(dir / "gt.txt") + " --est " + Q(dir / "est.txt") +
                 " --json --label mine --record " + Q(dir / "r/ate.json"),
             false);
  ASSERT_EQ(run.status, 0) << run.output;
  const nlohmann::json j = nlohmann::json::parse(run.output);
  for (const char* key : {"pairs", "ate_rmse", "ate_mean", "ate_median", "ate_max", "scale"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["pairs"], 60);
  EXPECT_GT(j["ate_rmse"].get<double>(), 0.003);
  EXPECT_LT(j["ate_rmse"].get<double>(), 0.012);
  EXPECT_EQ(j["scale"], 1.0);
  const nlohmann::json record = nlohmann::json::parse(ReadTextFile(dir / "r/ate.json"));
  EXPECT_EQ(record["stats"]["ate_rmse"], j["ate_rmse"]);
  EXPECT_EQ(record["info"]["label"], "mine");

  const CliResult rpe = RunCli(
      "eval rpe --gt " + Q(dir / "gt.txt") + " --est " + Q(dir / "est.txt") + " --json --delta 5",
      false);
  ASSERT_EQ(rpe.status, 0) << rpe.output;
  const nlohmann::json r = nlohmann::json::parse(rpe.output);
  EXPECT_TRUE(r.contains("rpe_trans_rmse"));
  EXPECT_EQ(r["rpe_pairs"], 11);

  const CliResult table =
      RunCli("table " + Q(dir / "r/ate.json") + " --format csv --columns ate_rmse,pairs");
  ASSERT_EQ(table.status, 0) << table.output;
  EXPECT_EQ(table.output.rfind("run,ate_rmse,pairs,source\nmine,", 0), 0u) << table.output;
  EXPECT_NE(table.output.find(",60," + (dir / "r/ate.json").string()), std::string::npos);
}

TEST(EvalCli, DepthJsonPerFrameAndRecord) {
  testing::TempDir dir;
  Image gt(4, 3, 1, 2.0f), pred(4, 3, 1, 2.5f);
  WriteDepth(dir / "gt/000000.png", gt, 5000.0);
  WriteDepth(dir / "pred/000000.exr", pred, 1.0);
  const CliResult run = RunCli("eval depth --gt " + Q(dir / "gt") + " --pred " + Q(dir / "pred") +
                                   " --json --per-frame " + Q(dir / "out/frames.csv"),
                               false);
  ASSERT_EQ(run.status, 0) << run.output;
  const nlohmann::json j = nlohmann::json::parse(run.output);
  EXPECT_DOUBLE_EQ(j["l1"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["abs_rel"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(j["delta1"].get<double>(), 0.0);  // 1.25 is not < 1.25
  EXPECT_DOUBLE_EQ(j["delta2"].get<double>(), 1.0);
  EXPECT_EQ(j["frames"], 1);
  EXPECT_TRUE(std::filesystem::exists(dir / "out/frames.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out/frames.json"));
}

// A renderer depth/ folder as the prediction: each frame is there as EXR (metres) and PNG
// (x 5000, here deliberately off by 0.1 m) - the EXR is read, and the run says so.
TEST(EvalCli, DepthPredictionFolderWithExrAndPngTwinsReadsTheExr) {
  testing::TempDir dir;
  for (const char* stem : {"000000", "000001"}) {
    WriteDepth(dir / "gt" / (std::string(stem) + ".exr"), Image(4, 3, 1, 2.0f), 1.0);
    WriteDepth(dir / "seq/depth" / (std::string(stem) + ".exr"), Image(4, 3, 1, 2.5f), 1.0);
    WriteDepth(dir / "seq/depth" / (std::string(stem) + ".png"), Image(4, 3, 1, 2.6f), 5000.0);
  }
  const CliResult run = RunCli("eval depth --gt " + Q(dir / "gt") + " --pred " +
                               Q(dir / "seq/depth") + " --json --record " + Q(dir / "r.json"));
  ASSERT_EQ(run.status, 0) << run.output;
  const std::string note = (dir / "seq/depth").string() +
                           ": 2 frames have both EXR and PNG depth; the EXR (metres) is used";
  EXPECT_EQ(run.output.rfind("codedvo: note: " + note + "\n", 0), 0u) << run.output;
  const nlohmann::json j = nlohmann::json::parse(run.output.substr(run.output.find('\n') + 1));
  EXPECT_NEAR(j["l1"].get<double>(), 0.5, 1e-6);
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(nlohmann::json::parse(ReadTextFile(dir / "r.json"))["info"]["inputs"]["pred_note"],
            note);
}

struct BadCase {
  std::string name;
  std::string args;      // With {d} for the temp folder.
  std::string expected;  // Substring of the error line.
};

std::string Expand(std::string text, const std::string& dir) {
  for (size_t at; (at = text.find("{d}")) != std::string::npos;)
    text.replace(at, 3, dir);
  return text;
}

TEST(EvalCli, BadInputsFailCleanly) {
  testing::TempDir dir;
  WriteTrajectories(dir);
  const std::string good = ReadTextFile(dir / "gt.txt");
  WriteTextFileAtomically(dir / "fields.txt", good + "2000 1 2 3 0 0 0\n");
  WriteTextFileAtomically(dir / "number.txt", "1 0 0 0 0 0 0 1\n2 0 0 abc 0 0 0 1\n");
  WriteTextFileAtomically(dir / "quat.txt", "1 0 0 0 0 0 0.5 0.5\n");
  WriteTextFileAtomically(dir / "order.txt", "1 0 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n");
  WriteTextFileAtomically(dir / "far.txt", "5 0 0 0 0 0 0 1\n6 1 0 0 0 0 0 1\n7 0 1 0 0 0 0 1\n");
  WriteDepth(dir / "gt/000000.png", Image(4, 3, 1, 2.0f), 5000.0);
  WriteDepth(dir / "gt/000001.png", Image(4, 3, 1, 2.0f), 5000.0);
  WriteDepth(dir / "small/000000.exr", Image(2, 3, 1, 2.0f), 1.0);
  WriteDepth(dir / "small/000001.exr", Image(2, 3, 1, 2.0f), 1.0);
  WriteDepth(dir / "one/000000.exr", Image(4, 3, 1, 2.0f), 1.0);
  WriteImage(dir / "eight/000000.png", Image(4, 3, 1, 0.5f));
  WriteImage(dir / "eight/000001.png", Image(4, 3, 1, 0.5f));
  WriteTextFileAtomically(dir / "notrecord.json", "[1, 2]");
  const std::string est = " --est {d}/est.txt --record {d}/out/r.json";
  const std::vector<BadCase> cases = {
      {"field count", "eval ate --gt {d}/fields.txt" + est, "fields.txt:62: expected 8 fields"},
      {"non-number", "eval ate --gt {d}/number.txt" + est, "number.txt:2: field 4 'abc'"},
      {"non-unit quaternion", "eval ate --gt {d}/quat.txt" + est, "quat.txt:1: quaternion norm"},
      {"non-increasing", "eval rpe --gt {d}/order.txt" + est, "order.txt:3: timestamp 2 is not"},
      {"missing file", "eval ate --gt {d}/nope.txt" + est, "nope.txt: trajectory file not found"},
      {"zero matches", "eval ate --gt {d}/far.txt" + est, "no timestamps of {d}/est.txt match"},
      {"depth size", "eval depth --gt {d}/gt --pred {d}/small --record {d}/out/r.json",
       "size mismatch, ground truth is 4x3 but prediction is 2x3"},
      {"depth partner",
       "eval depth --gt {d}/gt --pred {d}/one --per-frame {d}/out/f.csv --record {d}/out/r.json",
       "000001.png: ground truth has no prediction"},
      {"depth 8-bit", "eval depth --gt {d}/eight --pred {d}/gt --record {d}/out/r.json",
       "depth PNG must be 16-bit"},
      {"table record", "table {d}/notrecord.json --out {d}/out/t.md", "not a run record"},
      {"plot label count",
       "plot trajectory --gt {d}/gt.txt --est {d}/est.txt --label a --label b --out {d}/out/p.png",
       "--label: give one label per --est"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const CliResult run = RunCli(Expand(c.args, dir.path().string()));
    EXPECT_NE(run.status, 0);
    EXPECT_NE(run.output.find(Expand(c.expected, dir.path().string())), std::string::npos)
        << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
    EXPECT_EQ(testing::CountEntries(dir / "out"), 0) << "output written for " << c.name;
  }
}

// A record whose stats are nested 100,000 deep used to overflow the stack (exit 139); now it is
// one line naming the file, exit status 1, and nothing written.
TEST(EvalCli, TableRejectsDeeplyNestedRecords) {
  testing::TempDir dir;
  std::string object = "{\"info\": {}, \"stats\": ";
  for (int i = 0; i < 100000; ++i)
    object += "{\"a\": ";
  WriteTextFileAtomically(dir / "object.json", object + "1" + std::string(100001, '}'));
  WriteTextFileAtomically(dir / "array.json",
                          "{\"info\": {}, \"stats\": {\"a\": " + std::string(100000, '[') +
                              std::string(100000, ']') + "}}");
  for (const std::string name : {"object.json", "array.json"}) {
    const CliResult run = RunCli("table " + Q(dir / name) + " --out " + Q(dir / "out/t.md"));
    EXPECT_EQ(run.status, 1);
    EXPECT_EQ(run.output,
              "codedvo: error: " + (dir / name).string() + ": JSON nested deeper than 64 levels\n");
    EXPECT_EQ(ErrorOf([&] { ReadResultRecord(dir / name); }),
              (dir / name).string() + ": JSON nested deeper than 64 levels");
    EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  }
}

// A bad value typed on the command line gets an error naming the flag; the library's part of
// the message names the option field (apps/flag_names.h adds the flag).
TEST(EvalCli, BadFlagValuesNameTheFlagAndTheField) {
  testing::TempDir dir;
  WriteTrajectories(dir);
  WriteDepth(dir / "gt/000000.png", Image(4, 3, 1, 2.0f), 5000.0);
  WriteTextFileAtomically(dir / "r.json", R"({"info": {}, "stats": {"x": 1}})");
  const std::string traj = " --gt {d}/gt.txt --est {d}/est.txt";
  const std::string depth = "eval depth --gt {d}/gt --pred {d}/gt";
  const std::vector<BadCase> cases = {
      {"max diff", "eval ate" + traj + " --max-diff -1",
       "codedvo: error: --max-diff: association options: max_diff_s must be a finite number of "
       "seconds >= 0, got -1"},
      {"no match", "eval ate" + traj + " --max-diff 0",
       "codedvo: error: --max-diff, --offset: no timestamps of {d}/est.txt match {d}/gt.txt "
       "within max_diff_s 0 s (offset_s 0 s)"},
      {"rpe delta", "eval rpe" + traj + " --delta 0",
       "codedvo: error: --delta: rpe options: delta must be positive, got 0"},
      {"rpe pairs", "eval rpe" + traj + " --delta 500",
       "codedvo: error: --delta: rpe: delta 500 frames yields no pose pairs"},
      {"max depth", depth + " --max-depth -2",
       "codedvo: error: --max-depth: depth metrics options: max_depth_m must be positive "
       "(metres), got -2"},
      {"depth scale", depth + " --depth-scale 0",
       "codedvo: error: --depth-scale: depth eval options: gt_depth_scale must be positive, got "
       "0"},
      {"pred depth scale", depth + " --pred-depth-scale -1",
       "codedvo: error: --pred-depth-scale: depth eval options: pred_depth_scale must be "
       "positive, got -1"},
      {"digits", "table {d}/r.json --digits 30",
       "codedvo: error: --digits: table options: significant_digits must be in 1..17, got 30"},
      {"plot width", "plot trajectory" + traj + " --width 10 --out {d}/out/p.png",
       "codedvo: error: --width: trajectory plot options: width_px must be in 400..8000, got 10"},
      {"plot offset", "plot trajectory" + traj + " --offset inf --out {d}/out/p.png",
       "codedvo: error: --offset: association options: offset_s must be a finite number of "
       "seconds, got inf"},
      {"plot depth range", "plot depth --gt {d}/gt --min-depth 3 --max-depth 2 --out {d}/out/d.png",
       "codedvo: error: --min-depth, --max-depth: depth grid options: need 0 <= min_depth_m < "
       "max_depth_m, got 3 and 2"},
  };
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.name);
    const CliResult run = RunCli(Expand(c.args, dir.path().string()));
    EXPECT_NE(run.status, 0);
    EXPECT_EQ(run.output.rfind(Expand(c.expected, dir.path().string()), 0), 0u) << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1) << run.output;
    EXPECT_EQ(testing::CountEntries(dir / "out"), 0) << "output written for " << c.name;
  }
  // Enum flags allow exactly the names of the enum's table (CLI11 rejects the rest).
  const std::vector<BadCase> names = {
      {"align", "eval ate" + traj + " --align affine", "--align: affine not in {none,se3,sim3}"},
      {"plot align", "plot trajectory" + traj + " --align x --out {d}/out/p.png",
       "--align: x not in {none,se3,sim3}"},
      {"delta unit", "eval rpe" + traj + " --delta-unit m", "--delta-unit: m not in {f,s}"},
      {"format", "table {d}/r.json --format html", "--format: html not in {md,tex,csv}"},
  };
  for (const BadCase& c : names) {
    SCOPED_TRACE(c.name);
    const CliResult run = RunCli(Expand(c.args, dir.path().string()));
    EXPECT_NE(run.status, 0);
    EXPECT_NE(run.output.find(c.expected), std::string::npos) << run.output;
  }
}

// Each options struct's fields have one flag each on every command that uses it, with the
// table's help and default (the options are bound once, in their Table()).
TEST(EvalCli, EveryOptionFieldHasOneFlagWithItsHelpAndDefault) {
  auto help = [](const std::string& command) {
    const CliResult r = RunCli(command + " --help");
    EXPECT_EQ(r.status, 0) << r.output;
    return r.output;
  };
  testing::ExpectOneFlagPerField(help("eval ate"), AteOptions::Table());
  testing::ExpectOneFlagPerField(help("eval rpe"), RpeOptions::Table());
  testing::ExpectOneFlagPerField(help("plot trajectory"), AteOptions::Table());
  testing::ExpectOneFlagPerField(help("plot trajectory"), TrajectoryPlotOptions::Table());
  testing::ExpectOneFlagPerField(help("plot depth"), DepthGridOptions::Table());
  testing::ExpectOneFlagPerField(help("table"), TableOptions::Table());
  // The depth scales' defaults depend on the input: the help says which.
  const std::string depth = help("eval depth");
  testing::ExpectOneFlagPerField(depth, DepthEvalOptions::Table(),
                                 {"gt_depth_scale", "pred_depth_scale"});
  for (const char* flag : {"--depth-scale", "--pred-depth-scale"}) {
    const std::vector<std::string> entries = testing::FlagEntries(depth, flag);
    ASSERT_EQ(entries.size(), 1u) << flag;
    EXPECT_NE(entries[0].find("PNG code values per metre"), std::string::npos) << entries[0];
  }
  EXPECT_NE(depth.find("[default: 5000 (our sequences"), std::string::npos) << depth;
  EXPECT_NE(depth.find("[default: the ground truth's]"), std::string::npos) << depth;
  // The enum flags' defaults are the structs': se3 for ATE, none for RPE (as evo).
  EXPECT_NE(testing::FlagEntries(help("eval rpe"), "--align")[0].find("[default: none]"),
            std::string::npos);
}

// The run records hold the options as their tables write them, every field included.
TEST(EvalCli, RecordsHoldTheOptionsTablesJson) {
  testing::TempDir dir;
  WriteTrajectories(dir);
  const std::string traj = " --gt " + Q(dir / "gt.txt") + " --est " + Q(dir / "est.txt");
  ASSERT_EQ(
      RunCli("eval rpe" + traj + " --delta 2 --rel-tolerance 0.2 --record " + Q(dir / "rpe.json"))
          .status,
      0);
  const nlohmann::json rpe = nlohmann::json::parse(ReadTextFile(dir / "rpe.json"))["info"];
  RpeOptions expected;
  expected.delta = 2;
  expected.rel_tolerance = 0.2;
  nlohmann::json options = RpeOptions::Table().ToJson(expected);
  options["icl_nuim"] = false;
  EXPECT_EQ(rpe["options"], options);
  WriteDepth(dir / "gt/000000.png", Image(4, 3, 1, 2.0f), 5000.0);
  ASSERT_EQ(RunCli("eval depth --gt " + Q(dir / "gt") + " --pred " + Q(dir / "gt") +
                   " --near-limit-m 2 --record " + Q(dir / "depth.json"))
                .status,
            0);
  const nlohmann::json depth = nlohmann::json::parse(ReadTextFile(dir / "depth.json"))["info"];
  EXPECT_EQ(depth["options"]["near_limit_m"], 2.0);
  EXPECT_EQ(depth["options"]["gt_depth_scale"], 5000.0);
  EXPECT_EQ(depth["options"]["pred_depth_scale"], 5000.0);
  WriteTextFileAtomically(dir / "r.json", R"({"info": {}, "stats": {"x": 1}})");
  ASSERT_EQ(
      RunCli("table " + Q(dir / "r.json") + " --digits 3 --columns x --out " + Q(dir / "t.md"))
          .status,
      0);
  const nlohmann::json table = nlohmann::json::parse(ReadTextFile(dir / "t.json"))["info"];
  EXPECT_EQ(table["options"],
            (nlohmann::json{{"format", "md"}, {"columns", {"x"}}, {"significant_digits", 3}}));
}

// --version prints the CMake project version (core/run_record.h's CodedvoVersion, the one in
// every run record).
TEST(Cli, VersionIsTheProjectVersion) {
  const CliResult run = RunCli("--version");
  EXPECT_EQ(run.status, 0);
  EXPECT_EQ(run.output, "codedvo " CODEDVO_PROJECT_VERSION "\n");
}

int DistinctColours(const Image& image) {
  std::set<long> colours;
  for (size_t i = 0; i + 2 < image.pixels.size(); i += 3) {
    colours.insert(std::lround(image.pixels[i] * 255) * 65536 +
                   std::lround(image.pixels[i + 1] * 255) * 256 +
                   std::lround(image.pixels[i + 2] * 255));
  }
  return static_cast<int>(colours.size());
}

TEST(PlotCli, TrajectoryPlotHasTheRequestedSizeAndContent) {
  testing::TempDir dir;
  WriteTrajectories(dir);
  const CliResult run = RunCli("plot trajectory --gt " + Q(dir / "gt.txt") + " --est " +
                               Q(dir / "est.txt") + " --est " + Q(dir / "gt.txt") +
                               " --label noisy --label perfect --width 900 --height 500 --out " +
                               Q(dir / "fig/traj.png"));
  ASSERT_EQ(run.status, 0) << run.output;
  const Image png = ReadImage(dir / "fig/traj.png");
  EXPECT_EQ(png.width, 900);
  EXPECT_EQ(png.height, 500);
  EXPECT_EQ(png.channels, 3);
  EXPECT_GT(DistinctColours(png), 20);
  // The first estimate's colour (tab10 blue, RGB 31 119 180) is drawn.
  int blue = 0;
  for (size_t i = 0; i < png.PixelCount(); ++i) {
    blue += std::lround(png.pixels[3 * i] * 255) == 31 &&
            std::lround(png.pixels[3 * i + 1] * 255) == 119 &&
            std::lround(png.pixels[3 * i + 2] * 255) == 180;
  }
  EXPECT_GT(blue, 200);
  const nlohmann::json record = nlohmann::json::parse(ReadTextFile(dir / "fig/traj.json"));
  EXPECT_EQ(record["stats"]["estimates"].size(), 2u);
  EXPECT_LT(record["stats"]["estimates"][1]["ate_rmse"].get<double>(), 1e-9);
}

TEST(PlotCli, DepthGridHasTheExpectedLayout) {
  testing::TempDir dir;
  Image depth(64, 48, 1), rgb(64, 48, 3, 0.3f);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      depth.At(x, y) = 0.5f + 5.0f * x / 63.0f;
  WriteDepth(dir / "gt/000000.exr", depth, 1.0);
  WriteDepth(dir / "a/000000.exr", depth, 1.0);
  WriteDepth(dir / "b/000000.png", depth, 5000.0);
  WriteImage(dir / "rgb/000000.png", rgb);
  WriteImage(dir / "coded/000000.png", rgb);
  const CliResult run =
      RunCli("plot depth --gt " + Q(dir / "gt") + " --rgb " + Q(dir / "rgb") + " --coded " +
             Q(dir / "coded") + " --pred A=" + Q(dir / "a") + " --pred B=" + Q(dir / "b") +
             " --tile-width 128 --out " + Q(dir / "fig/depth.png"));
  ASSERT_EQ(run.status, 0) << run.output;
  const Image png = ReadImage(dir / "fig/depth.png");
  // 5 columns of 128 px + 4 px gaps, a 110 px colour bar; a 36 px header and one 96 px row.
  EXPECT_EQ(png.width, 5 * (128 + 4) + 4 + 110);
  EXPECT_EQ(png.height, 36 + 96 + 4 + 4);
  EXPECT_GT(DistinctColours(png), 100);
  // Inside the GT cell, the left (near) side is brighter than the right (far) side.
  const int gx = 4 + 2 * (128 + 4), gy = 36 + 48;
  auto luma = [&](int x, int y) { return png.At(x, y, 0) + png.At(x, y, 1) + png.At(x, y, 2); };
  EXPECT_GT(luma(gx + 5, gy), luma(gx + 122, gy) + 0.5f);
}

}  // namespace
}  // namespace codedvo
