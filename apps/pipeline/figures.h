// Stage 8 of `codedvo bench` (issue 13): the figures, through the evaluator's plots
// (evaluator/plots.h) and the optics' contact sheet (optics/psf_bank_io.h), into OUT/figures/:
//   trajectory_<test>.png  ground truth against each method's median-ATE trial (picked from
//                          its score record), aligned as scored;
//   depth_<test>.png       RGB | coded | GT | AiF | L1 | L_dw for three frames (the paper's
//                          Fig. 4);
//   psfs.png               the bank's PSFs, one tile per depth and channel.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "apps/pipeline/pipeline.h"
#include "apps/pipeline/stage_cache.h"
#include "apps/pipeline/track_stages.h"

namespace codedvo::optics {
struct PsfBank;
}

namespace codedvo::apps {

// Writes the figures of the test sequences, whose score records cache holds; returns their
// paths relative to run.out.
std::vector<std::filesystem::path> WriteFigures(const PipelineRun& run,
                                                const std::vector<SequencePlan>& tests,
                                                const std::string& coded_folder,
                                                const optics::PsfBank& bank,
                                                const StageCache& cache);

}  // namespace codedvo::apps
