// Helpers shared by the evaluator's subcommands (eval, plot, table): loading ground truth from a
// TUM file or a dataset folder (with the ICL-NUIM fix), and where run records go.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "core/trajectory.h"

namespace codedvo::apps {

// Ground truth from a TUM file, or from a dataset folder's groundtruth.txt
// (evaluator/datasets.h). icl_nuim: the file is ICL-NUIM's, so reflect it (T' = S T S); a folder
// detected as ICL-NUIM is reflected anyway.
Trajectory LoadGroundTruth(const std::filesystem::path& gt, bool icl_nuim);

// An estimate from a TUM file (nanosecond stamps are converted and reported on stderr).
Trajectory LoadEstimate(const std::filesystem::path& est);

// Record path for an output file: same folder and stem, extension ".json" (".record.json" if
// the output is itself .json).
std::filesystem::path RecordPathFor(const std::filesystem::path& output);

// Prints a note on stderr for each trajectory whose nanosecond stamps were converted.
void ReportNanoseconds(const Trajectory& trajectory);

// Shortest round-trip text of a number (for human-readable reports).
std::string Num(double value);

}  // namespace codedvo::apps
