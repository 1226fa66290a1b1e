#include "apps/eval_inputs.h"

#include <charconv>
#include <cstdio>

#include "core/error.h"
#include "evaluator/datasets.h"

namespace codedvo::apps {

void ReportNanoseconds(const Trajectory& trajectory) {
  if (trajectory.nanoseconds_converted) {
    std::fprintf(stderr, "codedvo: note: %s has nanosecond timestamps; converted to seconds\n",
                 trajectory.source.c_str());
  }
}

Trajectory LoadGroundTruth(const std::filesystem::path& gt, bool icl_nuim) {
  if (std::filesystem::is_directory(gt)) {
    const EvalDataset dataset =
        OpenEvalDataset(gt, icl_nuim ? DatasetKind::kIclNuim : DatasetKind::kAuto);
    Trajectory trajectory = ReadDatasetGroundTruth(dataset);
    ReportNanoseconds(trajectory);
    return trajectory;
  }
  Trajectory trajectory = ReadTumTrajectory(gt);
  ReportNanoseconds(trajectory);
  return icl_nuim ? ReflectIclNuim(trajectory) : trajectory;
}

Trajectory LoadEstimate(const std::filesystem::path& est) {
  Trajectory trajectory = ReadTumTrajectory(est);
  ReportNanoseconds(trajectory);
  return trajectory;
}

std::filesystem::path RecordPathFor(const std::filesystem::path& output) {
  std::filesystem::path record = output;
  record.replace_extension(output.extension() == ".json" ? ".record.json" : ".json");
  return record;
}

std::string Num(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.6f", value);
  return buffer;
}

}  // namespace codedvo::apps
