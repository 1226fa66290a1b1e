// `codedvo bench` (issue 13): the paper's benchmark as stages that talk through files under
// OUT/ and skip themselves when their configuration and inputs are unchanged
// (apps/pipeline/stage_cache.h). Each stage calls its module's library API:
//   1. render: every scene into OUT/sequences/<train|test>_<name>/ (renderer/sequence_writer.h);
//   2. code:   each sequence with the bank (optics/batch_coder.h), into the sequence folder.
// Training, prediction, tracking, scoring and the tables follow in later parts of the issue.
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
  bool progress = false;          // Progress bars on stderr.
};

// One sequence of the run: where it comes from and where it goes.
struct SequencePlan {
  std::string name;   // "train_livingroom", "test_diningroom", ... (unique).
  std::string scene;  // builtin:NAME or a glTF file.
  int frames = 0;
  std::filesystem::path folder;  // OUT/sequences/<name>.
};

// The run's sequences: train then test scenes, named after the builtin or the file's stem.
// Throws naming the scene when two sequences would share a name.
std::vector<SequencePlan> PlanSequences(const PipelineRun& run);

// Runs the stages in order, calling on_stage after each; returns what each did. Throws
// codedvo::Error naming the stage and the file at fault.
std::vector<StageResult> RunPipeline(const PipelineRun& run,
                                     const std::function<void(const StageResult&)>& on_stage);

}  // namespace codedvo::apps
