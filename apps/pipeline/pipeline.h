// `codedvo bench` (issue 13): the paper's benchmark as stages that talk through files under
// OUT/ and skip themselves when their configuration and inputs are unchanged
// (apps/pipeline/stage_cache.h). Each stage calls its module's library API:
//   1. render:  every scene into OUT/sequences/<train|test>_<name>/ (renderer/sequence_writer.h);
//   2. code:    each sequence with the bank (optics/batch_coder.h), into the sequence folder;
//   3. train:   the paper's three nets on the training sequences (net_stages.h);
//   4. predict: depth on the test sequences with each net (net_stages.h);
//   5. track:   each test sequence with each method, `trials` times (track_stages.h);
//   6. score:   ATE and depth metrics through the evaluator (track_stages.h);
//   7. tables:  OUT/tables.md, tables.tex, results.csv and the claims (tables.h);
//   8. figures: OUT/figures/ (figures.h).
// A stage's key chains the keys of the stages whose outputs it reads, so a change upstream redoes
// exactly what depends on it.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "apps/pipeline/pipeline_config.h"
#include "apps/pipeline/stage_cache.h"

namespace codedvo::apps {

struct PipelineRun {
  PipelineConfig config;
  std::string profile = "quick";  // The profile config started from (for the run record).
  std::filesystem::path out;      // Results folder.
  std::filesystem::path shared;   // The shared data folder: the default bank's home.
  int threads = 0;                // Worker threads (<= 0: all cores); outputs do not depend on it.
  // --dataset: real ICL-NUIM sequences (TUM-compatible form) to test on instead of the rendered
  // test scenes: a sequence folder (associations.txt) or a folder of them. The training scenes
  // are still rendered, coded and trained on.
  std::filesystem::path dataset;
  bool progress = false;          // Progress bars on stderr.
  std::string until = "figures";  // The last stage to run (one of kPipelineStages).
  // Sharding (a cluster's array job): the frame-parallel stages (render, code, predict) run
  // only the frames of index i with i % shard_count == shard_index, and write no stage record; an
  // unsharded run afterwards checks every frame, writes the records and runs the rest.
  int shard_index = 0;
  int shard_count = 1;
};

// Runs a frame-parallel stage through cache: the whole stage (StageCache::Run), or this run's
// shard of it (StageCache::RunShard, without outputs to remove or a record).
StageResult RunFrameStage(const PipelineRun& run, const StageCache& cache, const std::string& name,
                          const std::string& key, const std::vector<std::filesystem::path>& outputs,
                          const std::function<nlohmann::json()>& body);

// The stages in order.
inline const std::vector<std::string> kPipelineStages = {"render", "code",  "train",  "predict",
                                                         "track",  "score", "tables", "figures"};

// One sequence of the run: where it comes from and where it goes.
struct SequencePlan {
  std::string name;   // "train_livingroom", "test_diningroom", "test_lr_kt0", ... (unique).
  std::string scene;  // builtin:NAME or a glTF file; empty for a dataset's sequence.
  int frames = 0;
  std::filesystem::path folder;   // OUT/sequences/<name>, or OUT/datasets/<name> (the view of a
                                  // dataset's sequence that the stages write into).
  std::filesystem::path dataset;  // --dataset: the ICL-NUIM sequence itself (only read), or empty.
  // The stage whose key stands for the sequence's images: render/<name> or link/<name>.
  std::string OriginStage() const { return (dataset.empty() ? "render/" : "link/") + name; }
  // Whether the nets train on it (a training scene's sequence).
  bool Training() const { return name.rfind("train_", 0) == 0; }
};

// The run's sequences: train then test scenes (or --dataset's sequences), named after the
// builtin, the file's stem or the dataset folder. Throws naming the scene when two sequences
// would share a name, or naming the dataset folder when it holds no ICL-NUIM sequence.
std::vector<SequencePlan> PlanSequences(const PipelineRun& run);

// Runs the stages in order, calling on_stage after each; returns what each did. Throws
// codedvo::Error naming the stage and the file at fault.
std::vector<StageResult> RunPipeline(const PipelineRun& run,
                                     const std::function<void(const StageResult&)>& on_stage);

}  // namespace codedvo::apps
