// The benchmark pipeline's parts (apps/pipeline/): content hashes, the stage cache, the
// configuration and profiles, a tiny render + code run that a second run skips entirely, and a
// tiny run of every stage (with the libtorch module) whose tables are full and whose rerun skips.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/pipeline/content_hash.h"
#include "apps/pipeline/peer_stage.h"
#include "apps/pipeline/pipeline.h"
#include "apps/pipeline/stage_cache.h"
#include "core/atomic_file.h"
#include "core/json_fields.h"
#include "core/sequence_folder.h"
#include "core/trajectory.h"
#include "evaluator/datasets.h"
#include "evaluator/depthnet/depthnet_module.h"
#include "tests/test_util.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  explicit TempDir(const std::string& tag = "") {
    path_ = fs::temp_directory_path() /
            ("codedvo_pipeline_" +
             std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + tag);
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string HashOf(const std::vector<std::string>& fields) {
  ContentHash h;
  for (const std::string& f : fields)
    h.Add(f);
  return h.Hex();
}

TEST(ContentHash, SeparatesFieldsAndBytes) {
  EXPECT_EQ(HashOf({"abc"}), HashOf({"abc"}));
  EXPECT_EQ(HashOf({"abc"}).size(), 32u);
  EXPECT_NE(HashOf({"abc"}), HashOf({"abd"}));
  EXPECT_NE(HashOf({"ab", "c"}), HashOf({"a", "bc"}));
  EXPECT_NE(HashOf({""}), HashOf({}));
  EXPECT_NE(HashOf({std::string(9, 'x')}), HashOf({std::string(10, 'x')}));
}

TEST(ContentHash, TreeIsOrderFreeAndSkipsTemporariesAndNamedEntries) {
  TempDir a("_a"), b("_b");
  WriteFile(a.path() / "x/1.txt", "one");
  WriteFile(a.path() / "2.txt", "two");
  WriteFile(b.path() / "2.txt", "two");  // Written in the other order.
  WriteFile(b.path() / "x/1.txt", "one");
  WriteFile(b.path() / "x/3.txt.tmp.5", "half-written");
  WriteFile(b.path() / "Coded/4.png", "an output");
  const auto tree = [](const fs::path& dir, std::vector<std::string> skip) {
    ContentHash h;
    h.AddTree(dir, skip);
    return h.Hex();
  };
  EXPECT_EQ(tree(a.path(), {}), tree(b.path(), {"Cod"}));
  EXPECT_NE(tree(a.path(), {}), tree(b.path(), {}));
  WriteFile(b.path() / "x/1.txt", "One");
  EXPECT_NE(tree(a.path(), {}), tree(b.path(), {"Coded"}));
  EXPECT_THROW(tree(a.path() / "2.txt", {}), std::exception);
}

TEST(StageCache, SkipsAFinishedStageAndRedoesAStaleOne) {
  TempDir dir;
  const StageCache cache(dir.path());
  int runs = 0;
  const auto body = [&] {
    ++runs;
    WriteFile(dir.path() / "out/a.txt", "made by run " + std::to_string(runs));
    return nlohmann::json{{"run", runs}};
  };
  EXPECT_FALSE(cache.Run("s/one", "k1", {"out"}, body).skipped);
  const StageResult again = cache.Run("s/one", "k1", {"out"}, body);
  EXPECT_TRUE(again.skipped);
  EXPECT_EQ(again.stats["run"], 1);
  EXPECT_EQ(runs, 1);
  // Another key: the old outputs are removed before the stage runs again.
  WriteFile(dir.path() / "out/stale.txt", "from k1");
  EXPECT_FALSE(cache.Run("s/one", "k2", {"out"}, body).skipped);
  EXPECT_EQ(runs, 2);
  EXPECT_FALSE(fs::exists(dir.path() / "out/stale.txt"));
  // A missing output or a damaged record: runs again (and resumes over what is there).
  fs::remove_all(dir.path() / "out");
  EXPECT_FALSE(cache.Run("s/one", "k2", {"out"}, body).skipped);
  WriteFile(cache.RecordPath("s/one"), "{not json");
  EXPECT_FALSE(cache.Run("s/one", "k2", {"out"}, body).skipped);
  EXPECT_EQ(runs, 4);
  EXPECT_TRUE(cache.Run("s/one", "k2", {"out"}, body).skipped);
}

TEST(StageCache, AFailedStageLeavesNoRecord) {
  TempDir dir;
  const StageCache cache(dir.path());
  EXPECT_THROW(cache.Run("s", "k", {}, []() -> nlohmann::json { throw std::runtime_error("x"); }),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(cache.RecordPath("s")));
}

std::string ConfigError(const std::string& json_text) {
  PipelineConfig c;
  try {
    PipelineConfig::Table().ReadJson(nlohmann::json::parse(json_text), "c.json", &c);
    c.Check();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "no error";
}

TEST(PipelineConfig, ProfilesAndStrictKeys) {
  const PipelineConfig paper = PipelineConfig::ForProfile("paper");
  EXPECT_EQ(paper.width, 640);
  EXPECT_EQ(paper.train_frames, 1000);
  EXPECT_EQ(paper.net_width, 64);
  EXPECT_EQ(paper.batch, 3);
  EXPECT_EQ(paper.epochs, 80);
  EXPECT_DOUBLE_EQ(paper.learning_rate, 1e-4);
  EXPECT_EQ(paper.trials, 5);
  EXPECT_EQ(paper.crop, (std::array<int, 2>{0, 0}));  // Whole frames.
  EXPECT_FALSE(paper.random_crop);
  EXPECT_EQ(paper.lr_schedule, depthnet::LearningRateSchedule::kConstant);
  const PipelineConfig quick = PipelineConfig::ForProfile("quick");
  EXPECT_EQ(quick.crop, (std::array<int, 2>{64, 64}));
  EXPECT_TRUE(quick.random_crop);
  EXPECT_EQ(quick.lr_schedule, depthnet::LearningRateSchedule::kConstant);
  // Quick trains on near views; paper on builtin:handheld's, as its test sequences.
  EXPECT_EQ(quick.Handheld(true).target_min_m, 0.5);
  EXPECT_EQ(quick.Handheld(true).seed, 3u);
  EXPECT_EQ(paper.Handheld(true).target_min_m, renderer::HandheldOptions().target_min_m);
  EXPECT_EQ(paper.Handheld(true).pitch_min_deg, renderer::HandheldOptions().pitch_min_deg);
  EXPECT_EQ(paper.Handheld(true).seed, 1u);
  EXPECT_THROW(PipelineConfig::ForProfile("fast"), std::exception);
  EXPECT_EQ(ConfigError(R"({"render": {"width": 320}})"), "no error");
  EXPECT_NE(ConfigError(R"({"render": {"widht": 320}})").find("render.widht"), std::string::npos);
  EXPECT_NE(ConfigError(R"({"render": {"spp": 0}})").find("render.spp"), std::string::npos);
  EXPECT_NE(ConfigError(R"({"code": {"model": "blurry"}})").find("code.model"), std::string::npos);
  EXPECT_NE(ConfigError(R"({"train": {"crop": [200, 64]}})").find("train.crop"), std::string::npos);
  EXPECT_NE(ConfigError(R"({"train": {"crop": [0, 0]}})").find("train.random_crop"),
            std::string::npos);
  EXPECT_EQ(ConfigError(R"({"train": {"crop": [0, 0], "random_crop": false}})"), "no error");
  EXPECT_NE(ConfigError(R"({"code": {"pixel_pitch_ratio": 0.5}})").find("code.pixel_pitch_ratio"),
            std::string::npos);
  EXPECT_EQ(ConfigError(R"({"code": {"pixel_pitch_ratio": 2}})"), "no error");
  EXPECT_NE(ConfigError(R"({"train": {"lr_schedule": "step"}})").find("train.lr_schedule"),
            std::string::npos);
  EXPECT_NE(
      ConfigError(R"({"train": {"photometric_jitter": -0.1}})").find("train.photometric_jitter"),
      std::string::npos);
  EXPECT_NE(ConfigError(R"({"render": {"train_views": {"pitch_min_deg": -80}}})")
                .find("render.train_views: trajectory: need -60 <= pitch_min_deg"),
            std::string::npos);
  EXPECT_NE(ConfigError(R"({"render": {"train_views": {"height_m": [1.5, 1.0]}}})")
                .find("render.train_views"),
            std::string::npos);
  // The test sequences keep builtin:handheld's defaults; the training ones take the views.
  PipelineConfig views;
  views.seed = 4;
  views.train_view_target_min_m = 0.5;
  views.train_view_seed = 3;
  EXPECT_EQ(views.Handheld(true).target_min_m, 0.5);
  EXPECT_EQ(views.Handheld(true).seed, 3u);
  EXPECT_EQ(views.Handheld(false).target_min_m, renderer::HandheldOptions().target_min_m);
  EXPECT_EQ(views.Handheld(false).seed, 4u);
  views.train_view_fps = 2.0;
  EXPECT_EQ(views.Handheld(true).fps, 2.0);
  EXPECT_EQ(views.Handheld(false).fps, renderer::HandheldOptions().fps);
  EXPECT_NE(ConfigError(R"({"render": {"train_views": {"fps": 0}}})")
                .find("render.train_views: trajectory: fps must be positive"),
            std::string::npos);
}

// bench/paper.json is the paper profile, key for key (the README points users to it).
TEST(PipelineConfig, PaperJsonListsEveryKeyOfThePaperProfile) {
  const nlohmann::json file = nlohmann::json::parse(
      ReadTextFile(fs::path(CODEDVO_TEST_DIR) / ".." / "bench" / "paper.json"));
  EXPECT_EQ(file, PipelineConfig::Table().ToJson(PipelineConfig::ForProfile("paper")));
}

PipelineRun TinyRun(const fs::path& out) {
  PipelineRun run;
  run.config.train_scenes = {"builtin:livingroom"};
  run.config.test_scenes = {"builtin:diningroom"};
  run.config.width = 48;
  run.config.height = 36;
  run.config.train_frames = 2;
  run.config.test_frames = 1;
  run.config.spp = 2;
  run.config.crop = {32, 32};  // Random crops, as the quick profile's, within 48 x 36.
  run.out = out;
  run.shared = CODEDVO_SHARED_DIR;
  run.threads = 2;
  run.until = "code";
  run.config.orbslam2 = "";  // The peer is not deterministic: no check column here.
  return run;
}

std::vector<StageResult> RunQuietly(const PipelineRun& run) {
  return RunPipeline(run, [](const StageResult&) {});
}

TEST(Pipeline, RendersAndCodesThenSkipsEverythingUnchanged) {
  TempDir dir;
  PipelineRun run = TinyRun(dir.path());
  std::vector<StageResult> first = RunQuietly(run);
  ASSERT_EQ(first.size(), 4u);
  EXPECT_EQ(first[0].name, "render/train_livingroom");
  EXPECT_EQ(first[3].name, "code/test_diningroom/Codedphasecam-27Layered");
  for (const StageResult& s : first)
    EXPECT_FALSE(s.skipped) << s.name;
  const fs::path coded = dir.path() / "sequences/train_livingroom/Codedphasecam-27Layered";
  EXPECT_TRUE(fs::exists(coded / "000000.png"));
  EXPECT_TRUE(fs::exists(coded / "000001.png"));
  for (const StageResult& s : RunQuietly(run))
    EXPECT_TRUE(s.skipped) << s.name;
  // A new spp changes every rendering, so every code stage's input too.
  run.config.spp = 4;
  for (const StageResult& s : RunQuietly(run))
    EXPECT_FALSE(s.skipped) << s.name;
  // New training views render the training sequence again, not the test one.
  run.config.train_view_target_min_m = 1.0;
  const std::vector<StageResult> views = RunQuietly(run);
  EXPECT_FALSE(views[0].skipped);
  EXPECT_TRUE(views[1].skipped) << views[1].name;
  run.config.train_view_fps = 10.0;  // So does another frame rate of the training path.
  const std::vector<StageResult> fps = RunQuietly(run);
  EXPECT_FALSE(fps[0].skipped);
  EXPECT_TRUE(fps[1].skipped) << fps[1].name;
  // A new model codes again without rendering again.
  run.config.model = "linear";
  const std::vector<StageResult> linear = RunQuietly(run);
  EXPECT_TRUE(linear[0].skipped && linear[1].skipped);
  EXPECT_FALSE(linear[2].skipped || linear[3].skipped);
  EXPECT_TRUE(
      fs::exists(dir.path() / "sequences/test_diningroom/Codedphasecam-27Linear/000000.png"));
  // Back to layered: its record still holds (the linear images are not its input).
  run.config.model = "layered";
  for (const StageResult& s : RunQuietly(run))
    EXPECT_TRUE(s.skipped) << s.name;
  // Pixels twice the bank's: 13 x 13 kernels, so a guard band of 7 px (not 12), rendered anew.
  const fs::path camera = dir.path() / "sequences/test_diningroom/camera.json";
  EXPECT_EQ(ReadJsonFile(camera)["intrinsics"]["guard_px"], 12);
  run.config.pixel_pitch_ratio = 2.0;
  for (const StageResult& s : RunQuietly(run))
    EXPECT_FALSE(s.skipped) << s.name;
  EXPECT_EQ(ReadJsonFile(camera)["intrinsics"]["guard_px"], 7);
}

// Every stage on a few small frames and a tiny net.
PipelineRun TinyFullRun(const fs::path& out) {
  PipelineRun run = TinyRun(out);
  run.config.width = 64;
  run.config.height = 48;
  run.config.train_frames = 4;
  run.config.test_frames = 6;
  run.config.net_width = 4;
  run.config.epochs = 1;
  run.config.batch = 2;
  run.config.trials = 2;
  run.config.lr_schedule =
      depthnet::LearningRateSchedule::kCosine;  // Not the defaults, to see them reach the nets.
  run.config.photometric_jitter = 0.1;
  run.until = "figures";
  return run;
}

// The value column of results.csv, row by row (table,method,dataset,metric,value,record).
std::vector<std::string> CsvValues(const std::string& csv, std::vector<std::string>* records) {
  std::vector<std::string> values;
  std::istringstream lines(csv);
  std::string line;
  std::getline(lines, line);  // Header.
  while (std::getline(lines, line)) {
    std::vector<std::string> fields;
    std::istringstream row(line);
    std::string field;
    while (std::getline(row, field, ','))
      fields.push_back(field);
    if (fields.size() < 6) fields.resize(6);
    values.push_back(fields[4]);
    records->push_back(fields[5]);
  }
  return values;
}

TEST(Pipeline, EveryStageFillsEveryTableCellAndARerunSkipsThemAll) {
  if (!depthnet::DepthNetModuleBuilt())
    GTEST_SKIP() << "this build has no libtorch (CODEDVO_WITH_TORCH=OFF): no net to train";
  TempDir dir;
  const PipelineRun run = TinyFullRun(dir.path());
  const std::vector<StageResult> first = RunQuietly(run);
  // 2 render, 2 code, 3 train, 3 predict, 4 track, 4 score, tables, figures.
  ASSERT_EQ(first.size(), 20u);
  EXPECT_EQ(first[4].name, "train/aif_ldw");
  EXPECT_EQ(first[19].name, "figures");
  std::vector<std::string> records;
  const std::vector<std::string> values =
      CsvValues(ReadTextFile(dir.path() / "results.csv"), &records);
  ASSERT_EQ(values.size(), 16u);  // Tables I and II: 2 x 3 each; Table III: 4.
  for (size_t i = 0; i < values.size(); ++i) {
    ASSERT_FALSE(values[i].empty()) << "row " << i;
    EXPECT_TRUE(std::isfinite(std::stod(values[i]))) << values[i];
    EXPECT_TRUE(fs::exists(dir.path() / records[i])) << records[i];
  }
  const std::string tables = ReadTextFile(dir.path() / "tables.md");
  EXPECT_NE(tables.find("1. coded input beats AiF input in delta1: coded "), std::string::npos);
  EXPECT_EQ(tables.find("cannot be judged"), std::string::npos) << tables;
  for (const char* f :
       {"figures/psfs.png", "figures/trajectory_test_diningroom.png",
        "figures/depth_test_diningroom.png",
        "sequences/test_diningroom/trajectories/coded_ldw_trial2.txt",
        "sequences/test_diningroom/pred_depth_coded_l1/000005.exr", "nets/coded_ldw/best.pt"})
    EXPECT_TRUE(fs::exists(dir.path() / f)) << f;
  // The nets train with the config's schedule and augmentation.
  const nlohmann::json net = ReadJsonFile(dir.path() / "nets/coded_ldw/config.json")["options"];
  EXPECT_EQ(net["lr_schedule"], "cosine");
  EXPECT_EQ(net["photometric_jitter"], 0.1);
  for (const StageResult& s : RunQuietly(run))
    EXPECT_TRUE(s.skipped) << s.name;
  EXPECT_EQ(ReadTextFile(dir.path() / "tables.md"), tables);
}

TEST(Pipeline, ShardsRenderAndCodeTheirFramesAndTheWholeRunThenOnlyChecksThem) {
  TempDir dir;
  PipelineRun run = TinyRun(dir.path());
  run.config.train_frames = 3;
  run.shard_count = 2;
  for (int i = 0; i < 2; ++i) {
    run.shard_index = i;
    for (const StageResult& s : RunQuietly(run)) {
      EXPECT_FALSE(s.skipped) << s.name;
      EXPECT_FALSE(fs::exists(StageCache(dir.path()).RecordPath(s.name))) << s.name;
    }
  }
  run.shard_count = 1;
  run.shard_index = 0;
  const std::vector<StageResult> whole = RunQuietly(run);
  ASSERT_EQ(whole.size(), 4u);
  EXPECT_EQ(whole[0].stats["rendered"], 0);  // Every frame is a shard's.
  EXPECT_EQ(whole[0].stats["skipped"], 3);
  EXPECT_EQ(whole[2].stats["frames_coded"], 0);
  EXPECT_EQ(whole[2].stats["frames_skipped"], 3);
  // A shard of other settings does not remove the finished stage's outputs: it stops.
  run.config.spp = 3;
  run.shard_count = 2;
  const std::string message = testing::ErrorOf([&] { RunQuietly(run); });
  EXPECT_NE(message.find("other settings"), std::string::npos) << message;
  EXPECT_TRUE(fs::exists(dir.path() / "sequences/train_livingroom/rgb/000002.png"));
  // Only the frame-parallel stages take a shard.
  run.until = "tables";
  EXPECT_THROW(RunQuietly(run), std::exception);
}

// A rendered test sequence stored the ICL-NUIM way: frame-index stems and timestamps,
// depth-first associations.txt, depth PNGs x 5000, the ground truth reflected.
void WriteIclNuimCopy(const fs::path& sequence, const fs::path& icl) {
  const Trajectory gt = ReadTumTrajectory(sequence / "groundtruth.txt");
  Trajectory stored;
  std::string associations;
  for (size_t i = 0; i < gt.size(); ++i) {
    const std::string k = std::to_string(i);
    fs::create_directories(icl / "rgb");
    fs::create_directories(icl / "depth");
    fs::copy_file(sequence / "rgb" / (FrameStem(static_cast<int>(i)) + ".png"),
                  icl / "rgb" / (k + ".png"));
    fs::copy_file(sequence / "depth" / (FrameStem(static_cast<int>(i)) + ".png"),
                  icl / "depth" / (k + ".png"));
    associations += k + " depth/" + k + ".png " + k + " rgb/" + k + ".png\n";
    stored.poses.push_back(gt.poses[i]);
    stored.poses.back().timestamp_s = static_cast<double>(i);
  }
  WriteTextFileAtomically(icl / "associations.txt", associations);
  WriteTumTrajectory(icl / "groundtruth.txt", ReflectIclNuim(stored));
}

std::vector<std::string> FilesUnder(const fs::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    files.push_back(fs::relative(e.path(), dir).string());
  std::sort(files.begin(), files.end());
  return files;
}

TEST(Pipeline, ADatasetIsCodedPredictedTrackedAndScoredWithoutWritingIntoIt) {
  if (!depthnet::DepthNetModuleBuilt())
    GTEST_SKIP() << "this build has no libtorch (CODEDVO_WITH_TORCH=OFF): no net to train";
  TempDir dir;
  PipelineRun run = TinyFullRun(dir.path() / "synthetic");
  RunQuietly(run);
  const fs::path icl = dir.path() / "icl";
  WriteIclNuimCopy(dir.path() / "synthetic/sequences/test_diningroom", icl / "lr kt0");
  const std::vector<std::string> before = FilesUnder(icl);
  run.out = dir.path() / "real";
  run.dataset = icl;
  const std::vector<StageResult> stages = RunQuietly(run);
  std::vector<std::string> names;
  for (const StageResult& s : stages)
    names.push_back(s.name);
  EXPECT_EQ(names[1], "link/test_lr_kt0");
  EXPECT_EQ(names[3], "code/test_lr_kt0/Codedphasecam-27Layered");
  EXPECT_NE(std::find(names.begin(), names.end(), "predict/test_lr_kt0/coded_ldw"), names.end());
  EXPECT_EQ(std::find(names.begin(), names.end(), "render/test_diningroom"), names.end());
  EXPECT_EQ(FilesUnder(icl), before);  // Nothing written into the dataset.
  std::vector<std::string> records;
  const std::vector<std::string> values =
      CsvValues(ReadTextFile(run.out / "results.csv"), &records);
  ASSERT_EQ(values.size(), 16u);
  for (const std::string& v : values) {
    ASSERT_FALSE(v.empty());
    EXPECT_TRUE(std::isfinite(std::stod(v))) << v;
  }
  EXPECT_NE(ReadTextFile(run.out / "tables.md").find("| method | lr_kt0 | mean |"),
            std::string::npos);
  const nlohmann::json score =
      nlohmann::json::parse(ReadTextFile(run.out / "stages/score/test_lr_kt0/coded_ldw.json"));
  EXPECT_EQ(score["stats"]["depth"]["frames"], 6);
  EXPECT_TRUE(fs::exists(run.out / "datasets/test_lr_kt0/pred_depth_aif_ldw/5.exr"));
  // A folder without sequences names itself.
  run.dataset = dir.path() / "synthetic";
  const std::string message = testing::ErrorOf([&] { RunQuietly(run); });
  EXPECT_NE(message.find("no ICL-NUIM sequence here"), std::string::npos) << message;
}

TEST(Pipeline, ThePeerIsOffByRequestAndAFolderWithoutItsBuildIsNamed) {
  PipelineRun run;
  run.shared = CODEDVO_SHARED_DIR;
  run.config.orbslam2 = "";
  EXPECT_FALSE(FindPeer(run).has_value());
  run.config.orbslam2 = "/no/such/ORB_SLAM2";
  const std::string message = testing::ErrorOf([&] { FindPeer(run); });
  EXPECT_NE(message.find("/no/such/ORB_SLAM2"), std::string::npos) << message;
  EXPECT_NE(message.find("build.sh"), std::string::npos) << message;
}

TEST(Pipeline, UntilMustNameAStage) {
  TempDir dir;
  PipelineRun run = TinyRun(dir.path());
  run.until = "tabulate";
  const std::string message = testing::ErrorOf([&] { RunQuietly(run); });
  EXPECT_NE(message.find("'tabulate' is not a stage"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir.path() / "sequences"));
}

TEST(Pipeline, TwoScenesOfOneNameAreAnError) {
  TempDir dir;
  PipelineRun run = TinyRun(dir.path());
  run.config.test_scenes = {"builtin:diningroom", "builtin:diningroom"};
  const std::string message = testing::ErrorOf([&] { RunQuietly(run); });
  EXPECT_NE(message.find("test_diningroom"), std::string::npos) << message;
}

}  // namespace
}  // namespace codedvo::apps
