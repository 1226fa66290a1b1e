// codedvo eval ate | rpe | depth: trajectory errors with evo's semantics and depth-map metrics
// of the CodedVO paper (evaluator/). Figures go to stdout (text, or one JSON object with
// --json) and into a run record ({info, stats}) with --record FILE, or next to --per-frame CSV.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/eval_inputs.h"
#include "apps/flag_names.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/run_record.h"
#include "evaluator/datasets.h"
#include "evaluator/depth_eval.h"
#include "evaluator/trajectory_metrics.h"

namespace codedvo::apps {
namespace fs = std::filesystem;
namespace {

struct TrajectoryFlags {
  fs::path gt, est, record;
  std::string align;
  std::string label;
  double max_diff_s = 0.02;
  double offset_s = 0.0;
  bool json = false;
  bool icl_nuim = false;
};

void AddTrajectoryFlags(CLI::App* command, TrajectoryFlags* flags, const std::string& align) {
  flags->align = align;
  command
      ->add_option("--gt", flags->gt,
                   "Reference trajectory: TUM file (t tx ty tz qx qy qz qw, seconds, metres, "
                   "camera-to-world) or a dataset folder with groundtruth.txt")
      ->required();
  command->add_option("--est", flags->est, "Estimated trajectory, TUM file")->required();
  command
      ->add_option("--align", flags->align,
                   "Alignment of the estimate onto the reference: se3 (evo -a), sim3 (evo "
                   "-as) or none")
      ->check(CLI::IsMember(EnumNames(kAlignmentModeNames)))
      ->capture_default_str();
  command
      ->add_option("--max-diff", flags->max_diff_s,
                   "Largest timestamp difference of an associated pair, seconds")
      ->capture_default_str();
  command
      ->add_option("--offset", flags->offset_s,
                   "Time offset added to the estimate's timestamps, seconds")
      ->capture_default_str();
  command->add_flag("--json", flags->json, "Print one JSON object instead of text");
  command->add_flag("--icl-nuim", flags->icl_nuim,
                    "Ground truth is ICL-NUIM's TUM-form file: reflect it, T' = S T S with S = "
                    "diag(1,-1,1), to match images used with fy = +480");
  command->add_option("--record", flags->record, "Write the run record ({info, stats}) here");
  command->add_option("--label", flags->label, "Row name of this run in tables (info.label)");
}

RunRecord TrajectoryRecord(const std::string& stage, const TrajectoryFlags& flags,
                           const Trajectory& gt, const Trajectory& est,
                           const nlohmann::json& stats) {
  RunRecord record;
  record.stage = stage;
  record.label = flags.label;
  record.inputs = {{"gt", flags.gt.string()},
                   {"est", flags.est.string()},
                   {"gt_nanoseconds", gt.nanoseconds_converted},
                   {"est_nanoseconds", est.nanoseconds_converted}};
  record.options = {{"align", flags.align},
                    {"max_diff_s", flags.max_diff_s},
                    {"offset_s", flags.offset_s},
                    {"icl_nuim", flags.icl_nuim}};
  record.outputs = {flags.record.string()};
  record.stats = stats;
  return record;
}

std::string AssociationText(const AssociationReport& r) {
  char line[512];
  std::snprintf(line, sizeof(line),
                "association: %d pairs; reference %d poses (%d unmatched), estimate %d poses (%d "
                "unmatched); pairs cover %.1f%% of the reference time span (%s of %s s); max "
                "|dt| %s s\n",
                r.matched, r.ref_poses, r.ref_unmatched, r.est_poses, r.est_unmatched,
                100.0 * r.ref_coverage, Num(r.matched_span_s).c_str(), Num(r.ref_span_s).c_str(),
                Num(r.max_abs_diff_s).c_str());
  return line;
}

std::string StatsText(const ErrorStats& s, const std::string& unit) {
  std::string text;
  const std::pair<const char*, double> rows[] = {{"rmse", s.rmse},     {"mean", s.mean},
                                                 {"median", s.median}, {"std", s.std},
                                                 {"min", s.min},       {"max", s.max}};
  for (const auto& [name, value] : rows)
    text += "  " + std::string(name) + std::string(8 - std::string(name).size(), ' ') + Num(value) +
            " " + unit + "\n";
  return text;
}

void Emit(bool json, const nlohmann::json& stats, const std::string& text) {
  if (json) {
    std::printf("%s\n", stats.dump(2).c_str());
  } else {
    std::printf("%s", text.c_str());
  }
}

void RunAte(const TrajectoryFlags& flags, const CommandContext& context) {
  AteOptions options;
  options.align = ParseAlignmentMode(flags.align);
  options.association = {flags.max_diff_s, flags.offset_s};
  options.Check();
  const Trajectory gt = LoadGroundTruth(flags.gt, flags.icl_nuim);
  const Trajectory est = LoadEstimate(flags.est);
  const AteResult ate = ComputeAte(gt, est, options);
  nlohmann::json stats = ErrorStatsJson(ate.stats, "ate_");
  stats["pairs"] = ate.association.matched;
  stats["scale"] = ate.alignment.scale;
  stats["align"] = flags.align;
  stats["association"] = AssociationJson(ate.association);
  stats["alignment"] = {
      {"rotation",
       {{ate.alignment.rotation(0, 0), ate.alignment.rotation(0, 1), ate.alignment.rotation(0, 2)},
        {ate.alignment.rotation(1, 0), ate.alignment.rotation(1, 1), ate.alignment.rotation(1, 2)},
        {ate.alignment.rotation(2, 0), ate.alignment.rotation(2, 1),
         ate.alignment.rotation(2, 2)}}},
      {"translation_m",
       {ate.alignment.translation.x(), ate.alignment.translation.y(),
        ate.alignment.translation.z()}},
      {"scale", ate.alignment.scale}};
  std::string text = "ATE (translation, " + flags.align + " alignment) of " + flags.est.string() +
                     " against " + flags.gt.string() + "\n" + AssociationText(ate.association) +
                     StatsText(ate.stats, "m");
  if (options.align == AlignmentMode::kSim3) text += "  scale   " + Num(ate.alignment.scale) + "\n";
  if (!flags.record.empty()) {
    const RunRecord record = TrajectoryRecord("eval ate", flags, gt, est, stats);
    WriteRunRecord(flags.record, context.command_line, record);
  }
  Emit(flags.json, stats, text);
}

struct RpeFlags {
  TrajectoryFlags trajectory;
  double delta = 1.0;
  std::string delta_unit = "f";
  bool all_pairs = false;
};

void RunRpe(const RpeFlags& flags, const CommandContext& context) {
  RpeOptions options;
  options.align = ParseAlignmentMode(flags.trajectory.align);
  options.association = {flags.trajectory.max_diff_s, flags.trajectory.offset_s};
  options.delta = flags.delta;
  options.delta_unit = ParseRpeDeltaUnit(flags.delta_unit);
  options.all_pairs = flags.all_pairs;
  options.Check();
  const Trajectory gt = LoadGroundTruth(flags.trajectory.gt, flags.trajectory.icl_nuim);
  const Trajectory est = LoadEstimate(flags.trajectory.est);
  const RpeResult rpe = ComputeRpe(gt, est, options);
  nlohmann::json stats = ErrorStatsJson(rpe.translation_m, "rpe_trans_");
  stats.update(ErrorStatsJson(rpe.rotation_deg, "rpe_rot_deg_"));
  stats["pairs"] = rpe.association.matched;
  stats["rpe_pairs"] = static_cast<int>(rpe.pose_pairs.size());
  stats["delta"] = flags.delta;
  stats["delta_unit"] = flags.delta_unit;
  stats["association"] = AssociationJson(rpe.association);
  const std::string text =
      "RPE (delta " + Num(flags.delta) + " " + (flags.delta_unit == "f" ? "frames" : "s") + ", " +
      std::to_string(rpe.pose_pairs.size()) + " pose pairs) of " + flags.trajectory.est.string() +
      " against " + flags.trajectory.gt.string() + "\n" + AssociationText(rpe.association) +
      "translation:\n" + StatsText(rpe.translation_m, "m") + "rotation:\n" +
      StatsText(rpe.rotation_deg, "deg");
  if (!flags.trajectory.record.empty()) {
    RunRecord record = TrajectoryRecord("eval rpe", flags.trajectory, gt, est, stats);
    record.options["delta"] = flags.delta;
    record.options["delta_unit"] = flags.delta_unit;
    record.options["all_pairs"] = flags.all_pairs;
    WriteRunRecord(flags.trajectory.record, context.command_line, record);
  }
  Emit(flags.trajectory.json, stats, text);
}

struct DepthFlags {
  fs::path gt, pred, per_frame, record;
  std::string label;
  double max_depth_m = 6.0;
  std::optional<double> depth_scale;
  std::optional<double> pred_depth_scale;
  bool json = false;
  bool icl_nuim = false;
  int threads = 0;
};

bool IsDatasetRoot(const fs::path& path) {
  return fs::is_directory(path) &&
         (fs::is_directory(path / "depth") || fs::is_regular_file(path / "associations.txt") ||
          fs::is_regular_file(path / "depth.txt"));
}

void RunDepth(const DepthFlags& flags, const CommandContext& context) {
  DepthEvalOptions options;
  options.metrics.max_depth_m = flags.max_depth_m;
  options.threads = flags.threads;
  double default_scale = 5000.0;  // docs/design.md: our depth/ PNGs and TUM / ICL-NUIM.
  std::vector<DepthFilePair> pairs;
  if (IsDatasetRoot(flags.gt)) {
    const EvalDataset dataset =
        OpenEvalDataset(flags.gt, flags.icl_nuim ? DatasetKind::kIclNuim : DatasetKind::kAuto);
    default_scale = dataset.listing.depth_scale;
    std::vector<fs::path> gt_files;
    for (const RgbdFrameFiles& f : dataset.listing.frames)
      gt_files.push_back(f.depth);
    pairs = PairDepthFileList(gt_files, flags.gt.string(), flags.pred);
  } else {
    pairs = PairDepthFiles(flags.gt, flags.pred);
  }
  options.gt_depth_scale = flags.depth_scale.value_or(default_scale);
  options.pred_depth_scale = flags.pred_depth_scale.value_or(options.gt_depth_scale);
  options.Check();
  const DepthEvalResult result = EvaluateDepth(pairs, options);
  nlohmann::json stats = DepthMetricsJson(result.mean);
  stats["frames"] = static_cast<int>(result.frames.size());
  stats["frames_without_valid_pixels"] = result.frames_without_valid_pixels;
  stats["averaging"] = "per-frame mean";
  stats["pooled"] = DepthMetricsJson(result.pooled);
  RunRecord record;
  record.stage = "eval depth";
  record.label = flags.label;
  record.inputs = {{"gt", flags.gt.string()}, {"pred", flags.pred.string()}};
  record.options = {{"max_depth_m", flags.max_depth_m},
                    {"gt_depth_scale", options.gt_depth_scale},
                    {"pred_depth_scale", options.pred_depth_scale},
                    {"icl_nuim", flags.icl_nuim}};
  record.stats = stats;
  if (!flags.per_frame.empty()) WriteTextFileAtomically(flags.per_frame, DepthPerFrameCsv(result));
  const fs::path record_path =
      !flags.record.empty()
          ? flags.record
          : (!flags.per_frame.empty() ? RecordPathFor(flags.per_frame) : fs::path());
  if (!record_path.empty()) {
    if (!flags.per_frame.empty()) record.outputs.push_back(flags.per_frame.string());
    record.outputs.push_back(record_path.string());
    WriteRunRecord(record_path, context.command_line, record);
  }
  const DepthMetrics& m = result.mean;
  char text[1024];
  std::snprintf(text, sizeof(text),
                "depth metrics of %s against %s (%zu frames, per-frame mean; valid: 0 < gt <= "
                "%s m, pred > 0)\n  delta1   %.6f\n  delta2   %.6f\n  delta3   %.6f\n  abs_rel  "
                "%.6f\n  sq_rel   %.6f m\n  rmse     %.6f m\n  rmse_log %.6f\n  l1       %.6f m\n"
                "  l1_lt3   %.6f m\n",
                flags.pred.string().c_str(), flags.gt.string().c_str(), result.frames.size(),
                Num(flags.max_depth_m).c_str(), m.delta1, m.delta2, m.delta3, m.abs_rel, m.sq_rel,
                m.rmse, m.rmse_log, m.l1, m.l1_lt3);
  Emit(flags.json, stats, text);
}

}  // namespace

void AddEvalCommand(CLI::App& app, const CommandContext& context) {
  CLI::App* eval = app.add_subcommand("eval", "Score trajectories (ATE, RPE) and depth maps");
  eval->require_subcommand(1);

  auto ate = std::make_shared<TrajectoryFlags>();
  CLI::App* ate_cmd = eval->add_subcommand(
      "ate", "Absolute trajectory error (translation), as evo_ape tum GT EST -a / -as");
  AddTrajectoryFlags(ate_cmd, ate.get(), "se3");
  ate_cmd->callback(
      NamingFlags(TrajectoryFieldFlags(), [ate, &context] { RunAte(*ate, context); }));

  auto rpe = std::make_shared<RpeFlags>();
  CLI::App* rpe_cmd = eval->add_subcommand(
      "rpe", "Relative pose error (translation m, rotation deg), as evo_rpe tum GT EST");
  AddTrajectoryFlags(rpe_cmd, &rpe->trajectory, "none");
  rpe_cmd->add_option("--delta", rpe->delta, "Pose pair distance, in --delta-unit")
      ->capture_default_str();
  rpe_cmd->add_option("--delta-unit", rpe->delta_unit, "f: frames (evo), s: seconds")
      ->check(CLI::IsMember(EnumNames(kRpeDeltaUnitNames)))
      ->capture_default_str();
  rpe_cmd->add_flag("--all-pairs", rpe->all_pairs,
                    "Use every pair (i, i+delta) instead of consecutive pairs (evo --all_pairs)");
  FieldFlags rpe_fields = TrajectoryFieldFlags();
  rpe_fields.insert(rpe_fields.end(), {{"delta", "--delta"}, {"delta_unit", "--delta-unit"}});
  rpe_cmd->callback(NamingFlags(rpe_fields, [rpe, &context] { RunRpe(*rpe, context); }));

  auto depth = std::make_shared<DepthFlags>();
  CLI::App* depth_cmd =
      eval->add_subcommand("depth", "Depth-map metrics of the CodedVO paper (Tables I, II)");
  depth_cmd
      ->add_option("--gt", depth->gt,
                   "Ground-truth depth: file, folder (files matched by stem) or dataset folder")
      ->required();
  depth_cmd->add_option("--pred", depth->pred, "Predicted depth: file or folder")->required();
  depth_cmd->add_option("--max-depth", depth->max_depth_m, "Largest valid ground truth, metres")
      ->capture_default_str();
  depth_cmd->add_option("--depth-scale", depth->depth_scale,
                        "PNG code values per metre of the ground truth (default 5000, as our "
                        "sequences and TUM / ICL-NUIM; a dataset folder brings its own: CodedVO / "
                        "NYU 1000)");
  depth_cmd->add_option("--pred-depth-scale", depth->pred_depth_scale,
                        "PNG code values per metre of the prediction (default: --depth-scale)");
  depth_cmd->add_option("--per-frame", depth->per_frame,
                        "Write per-frame metrics as CSV here (the run record goes beside it)");
  depth_cmd->add_option("--record", depth->record, "Write the run record ({info, stats}) here");
  depth_cmd->add_option("--label", depth->label, "Row name of this run in tables (info.label)");
  depth_cmd->add_option("--threads", depth->threads, "Frames read in parallel (0: all cores)")
      ->capture_default_str();
  depth_cmd->add_flag("--json", depth->json, "Print one JSON object instead of text");
  depth_cmd->add_flag("--icl-nuim", depth->icl_nuim,
                      "Ground truth is ICL-NUIM (PNG x5000; a folder is read as ICL-NUIM)");
  const FieldFlags depth_fields = {{"max_depth_m", "--max-depth"},
                                   {"gt_depth_scale", "--depth-scale"},
                                   {"pred_depth_scale", "--pred-depth-scale"}};
  depth_cmd->callback(NamingFlags(depth_fields, [depth, &context] { RunDepth(*depth, context); }));
}

}  // namespace codedvo::apps
