// The benchmark pipeline's parts (apps/pipeline/): content hashes, the stage cache, the
// configuration and profiles, and a tiny render + code run that a second run skips entirely.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "apps/pipeline/content_hash.h"
#include "apps/pipeline/pipeline.h"
#include "apps/pipeline/stage_cache.h"
#include "core/json_fields.h"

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
  EXPECT_THROW(PipelineConfig::ForProfile("fast"), std::exception);
  EXPECT_EQ(ConfigError(R"({"render": {"width": 320}})"), "no error");
  EXPECT_NE(ConfigError(R"({"render": {"widht": 320}})").find("render.widht"), std::string::npos);
  EXPECT_NE(ConfigError(R"({"render": {"spp": 0}})").find("render.spp"), std::string::npos);
  EXPECT_NE(ConfigError(R"({"code": {"model": "blurry"}})").find("code.model"), std::string::npos);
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
  run.out = out;
  run.shared = CODEDVO_SHARED_DIR;
  run.threads = 2;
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
}

TEST(Pipeline, TwoScenesOfOneNameAreAnError) {
  TempDir dir;
  PipelineRun run = TinyRun(dir.path());
  run.config.test_scenes = {"builtin:diningroom", "builtin:diningroom"};
  try {
    RunQuietly(run);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("test_diningroom"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace codedvo::apps
