// codedvo eval ate | rpe | depth: trajectory errors with evo's semantics and depth-map metrics
// of the CodedVO paper (evaluator/). Figures go to stdout (text, or one JSON object with
// --json) and into a run record ({info, stats}) with --record FILE, or next to --per-frame CSV.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/eval_inputs.h"
#include "apps/flag_names.h"
#include "apps/option_flags.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/limits.h"
#include "core/run_record.h"
#include "evaluator/datasets.h"
#include "evaluator/depth_eval.h"
#include "evaluator/trajectory_metrics.h"

namespace codedvo::apps {
namespace fs = std::filesystem;
namespace {

// The flags of eval ate and rpe that are not an options field.
struct TrajectoryFlags {
  fs::path gt, est, record;
  std::string label;
  bool json = false;
  bool icl_nuim = false;
};

// --gt and --est, then the options' table-bound flags (bind), then the output flags.
template <typename Options>
std::unique_ptr<OptionFlags<Options>> AddTrajectoryFlags(CLI::App* command,
                                                         TrajectoryFlags* flags) {
  command
      ->add_option("--gt", flags->gt,
                   "Reference trajectory: TUM file (t tx ty tz qx qy qz qw, seconds, metres, "
                   "camera-to-world) or a dataset folder with groundtruth.txt")
      ->required();
  command->add_option("--est", flags->est, "Estimated trajectory, TUM file")->required();
  auto options = std::make_unique<OptionFlags<Options>>(command, Options::Table());
  command->add_flag("--json", flags->json, "Print one JSON object instead of text");
  command->add_flag("--icl-nuim", flags->icl_nuim,
                    "Ground truth is ICL-NUIM's TUM-form file: reflect it, T' = S T S with S = "
                    "diag(1,-1,1), to match images used with fy = +480");
  command->add_option("--record", flags->record, "Write the run record ({info, stats}) here");
  command->add_option("--label", flags->label, "Row name of this run in tables (info.label)");
  return options;
}

// options: the metric's options as their table writes them.
RunRecord TrajectoryRecord(const std::string& stage, const TrajectoryFlags& flags,
                           const Trajectory& gt, const Trajectory& est, nlohmann::json options,
                           const nlohmann::json& stats) {
  RunRecord record;
  record.stage = stage;
  record.label = flags.label;
  record.inputs = {{"gt", flags.gt.string()},
                   {"est", flags.est.string()},
                   {"gt_nanoseconds", gt.nanoseconds_converted},
                   {"est_nanoseconds", est.nanoseconds_converted}};
  record.options = std::move(options);
  record.options["icl_nuim"] = flags.icl_nuim;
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

struct AteFlags {
  TrajectoryFlags trajectory;
  std::unique_ptr<OptionFlags<AteOptions>> options;  // One flag per AteOptions field.
};

void RunAte(const AteFlags& ate_flags, const CommandContext& context) {
  const TrajectoryFlags& flags = ate_flags.trajectory;
  AteOptions options;
  ate_flags.options->Apply(&options);
  options.Check();
  const std::string align = AlignmentModeName(options.align);
  const Trajectory gt = LoadGroundTruth(flags.gt, flags.icl_nuim);
  const Trajectory est = LoadEstimate(flags.est);
  const AteResult ate = ComputeAte(gt, est, options);
  nlohmann::json stats = ErrorStatsJson(ate.stats, "ate_");
  stats["pairs"] = ate.association.matched;
  stats["scale"] = ate.alignment.scale;
  stats["align"] = align;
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
  std::string text = "ATE (translation, " + align + " alignment) of " + flags.est.string() +
                     " against " + flags.gt.string() + "\n" + AssociationText(ate.association) +
                     StatsText(ate.stats, "m");
  if (options.align == AlignmentMode::kSim3) text += "  scale   " + Num(ate.alignment.scale) + "\n";
  if (!flags.record.empty()) {
    const RunRecord record =
        TrajectoryRecord("eval ate", flags, gt, est, AteOptions::Table().ToJson(options), stats);
    WriteRunRecord(flags.record, context.command_line, record);
  }
  Emit(flags.json, stats, text);
}

struct RpeFlags {
  TrajectoryFlags trajectory;
  std::unique_ptr<OptionFlags<RpeOptions>> options;  // One flag per RpeOptions field.
};

void RunRpe(const RpeFlags& flags, const CommandContext& context) {
  RpeOptions options;
  flags.options->Apply(&options);
  options.Check();
  const std::string delta_unit = EnumName(kRpeDeltaUnitNames, options.delta_unit);
  const Trajectory gt = LoadGroundTruth(flags.trajectory.gt, flags.trajectory.icl_nuim);
  const Trajectory est = LoadEstimate(flags.trajectory.est);
  const RpeResult rpe = ComputeRpe(gt, est, options);
  nlohmann::json stats = ErrorStatsJson(rpe.translation_m, "rpe_trans_");
  stats.update(ErrorStatsJson(rpe.rotation_deg, "rpe_rot_deg_"));
  stats["pairs"] = rpe.association.matched;
  stats["rpe_pairs"] = static_cast<int>(rpe.pose_pairs.size());
  stats["delta"] = options.delta;
  stats["delta_unit"] = delta_unit;
  stats["association"] = AssociationJson(rpe.association);
  const std::string text = "RPE (delta " + Num(options.delta) + " " +
                           (options.delta_unit == RpeDeltaUnit::kFrames ? "frames" : "s") + ", " +
                           std::to_string(rpe.pose_pairs.size()) + " pose pairs) of " +
                           flags.trajectory.est.string() + " against " +
                           flags.trajectory.gt.string() + "\n" + AssociationText(rpe.association) +
                           "translation:\n" + StatsText(rpe.translation_m, "m") + "rotation:\n" +
                           StatsText(rpe.rotation_deg, "deg");
  if (!flags.trajectory.record.empty()) {
    const RunRecord record = TrajectoryRecord("eval rpe", flags.trajectory, gt, est,
                                              RpeOptions::Table().ToJson(options), stats);
    WriteRunRecord(flags.trajectory.record, context.command_line, record);
  }
  Emit(flags.trajectory.json, stats, text);
}

struct DepthFlags {
  fs::path gt, pred, per_frame, record;
  std::string label;
  bool json = false;
  bool icl_nuim = false;
  int threads = 0;
  std::unique_ptr<OptionFlags<DepthEvalOptions>> options;  // One flag per table field.
};

bool IsDatasetRoot(const fs::path& path) {
  return fs::is_directory(path) &&
         (fs::is_directory(path / "depth") || fs::is_regular_file(path / "associations.txt") ||
          fs::is_regular_file(path / "depth.txt"));
}

// The (gt, pred) pairs and the options in force; a scale flag not given defaults to the dataset
// folder's (5000 for plain files and folders), the prediction's to the ground truth's.
std::vector<DepthFilePair> ResolveDepthInputs(const DepthFlags& flags, DepthEvalOptions* options) {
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
  flags.options->Apply(options);
  if (!flags.options->Given("gt_depth_scale")) options->gt_depth_scale = default_scale;
  if (!flags.options->Given("pred_depth_scale"))
    options->pred_depth_scale = options->gt_depth_scale;
  options->threads = flags.threads;
  options->Check();
  return pairs;
}

// The bins as a small table (pooled over pixels), or nothing without bins.
std::string DepthBinsText(const DepthBinSums& bins) {
  if (bins.BinCount() == 0) return "";
  std::string text =
      "  by ground-truth depth (pooled pixels):\n    from_m  to_m   share  delta1  "
      "l1_m    mean_gt_m  mean_pred_m\n";
  for (const nlohmann::json& b : DepthBinsJson(bins)) {
    char line[160];
    auto num = [](const nlohmann::json& v) { return v.is_null() ? NAN : v.get<double>(); };
    std::snprintf(line, sizeof(line), "    %-7.2f %-6.2f %-6.3f %-7.3f %-7.3f %-10.3f %.3f\n",
                  num(b["from_m"]), num(b["to_m"]), num(b["share"]), num(b["delta1"]), num(b["l1"]),
                  num(b["mean_gt_m"]), num(b["mean_pred_m"]));
    text += line;
  }
  return text;
}

std::string DepthText(const DepthFlags& flags, const DepthEvalOptions& options,
                      const DepthEvalResult& result) {
  const DepthMetrics& m = result.mean;
  char text[1024];
  std::snprintf(text, sizeof(text),
                "depth metrics of %s against %s (%zu frames, per-frame mean; valid: 0 < gt <= "
                "%s m, pred > 0)\n  delta1   %.6f\n  delta2   %.6f\n  delta3   %.6f\n  abs_rel  "
                "%.6f\n  sq_rel   %.6f m\n  rmse     %.6f m\n  rmse_log %.6f\n  l1       %.6f m\n"
                "  l1_lt3   %.6f m\n",
                flags.pred.string().c_str(), flags.gt.string().c_str(), result.frames.size(),
                Num(options.metrics.max_depth_m).c_str(), m.delta1, m.delta2, m.delta3, m.abs_rel,
                m.sq_rel, m.rmse, m.rmse_log, m.l1, m.l1_lt3);
  return text + DepthBinsText(result.bins);
}

void RunDepth(const DepthFlags& flags, const CommandContext& context) {
  DepthEvalOptions options;
  const std::vector<DepthFilePair> pairs = ResolveDepthInputs(flags, &options);
  const DepthEvalResult result = EvaluateDepth(pairs, options);
  nlohmann::json stats = DepthMetricsJson(result.mean);
  stats["frames"] = static_cast<int>(result.frames.size());
  stats["frames_without_valid_pixels"] = result.frames_without_valid_pixels;
  stats["averaging"] = "per-frame mean";
  stats["pooled"] = DepthMetricsJson(result.pooled);
  if (result.bins.BinCount() > 0) stats["bins"] = DepthBinsJson(result.bins);
  RunRecord record;
  record.stage = "eval depth";
  record.label = flags.label;
  record.inputs = {{"gt", flags.gt.string()}, {"pred", flags.pred.string()}};
  const int twins = CountExrPngTwins(flags.pred);
  if (twins > 0) {  // A renderer depth/ folder as the prediction: say which file was read.
    const std::string note = flags.pred.string() + ": " + std::to_string(twins) +
                             " frames have both EXR and PNG depth; the EXR (metres) is used";
    std::fprintf(stderr, "codedvo: note: %s\n", note.c_str());
    record.inputs["pred_note"] = note;
  }
  record.options = DepthEvalOptions::Table().ToJson(options);
  record.options["icl_nuim"] = flags.icl_nuim;
  record.stats = stats;
  AtomicFileSet outputs;  // The per-frame table and the record together.
  if (!flags.per_frame.empty()) {
    outputs.Write(flags.per_frame, [&](const fs::path& temp) {
      WriteTextFileAtomically(temp, DepthPerFrameCsv(result));
    });
  }
  const fs::path record_path =
      !flags.record.empty()
          ? flags.record
          : (!flags.per_frame.empty() ? RecordPathFor(flags.per_frame) : fs::path());
  if (!record_path.empty()) {
    if (!flags.per_frame.empty()) record.outputs.push_back(flags.per_frame.string());
    record.outputs.push_back(record_path.string());
    outputs.Write(record_path, [&](const fs::path& temp) {
      WriteRunRecord(temp, context.command_line, record);
    });
  }
  outputs.Commit();
  Emit(flags.json, stats, DepthText(flags, options, result));
}

void AddDepthCommand(CLI::App* eval, const CommandContext& context) {
  auto depth = std::make_shared<DepthFlags>();
  CLI::App* depth_cmd =
      eval->add_subcommand("depth", "Depth-map metrics of the CodedVO paper (Tables I, II)");
  depth_cmd
      ->add_option("--gt", depth->gt,
                   "Ground-truth depth: file, folder (files matched by stem) or dataset folder")
      ->required();
  depth_cmd->add_option("--pred", depth->pred, "Predicted depth: file or folder")->required();
  depth->options =
      std::make_unique<OptionFlags<DepthEvalOptions>>(depth_cmd, DepthEvalOptions::Table());
  depth->options->DocumentDefault("gt_depth_scale",
                                  "5000 (our sequences, TUM / ICL-NUIM), or a dataset "
                                  "folder's own (CodedVO / NYU 1000)");
  depth->options->DocumentDefault("pred_depth_scale", "the ground truth's");
  depth_cmd->add_option("--per-frame", depth->per_frame,
                        "Write per-frame metrics as CSV here (the run record goes beside it)");
  depth_cmd->add_option("--record", depth->record, "Write the run record ({info, stats}) here");
  depth_cmd->add_option("--label", depth->label, "Row name of this run in tables (info.label)");
  depth_cmd
      ->add_option("--threads", depth->threads,
                   "Frames read in parallel (0: all cores, at most 1024)")
      ->check(IntegerIn(0, kMaxThreads))
      ->capture_default_str();
  depth_cmd->add_flag("--json", depth->json, "Print one JSON object instead of text");
  depth_cmd->add_flag("--icl-nuim", depth->icl_nuim,
                      "Ground truth is ICL-NUIM (PNG x5000; a folder is read as ICL-NUIM)");
  depth_cmd->callback(
      NamingFlags(depth->options->Fields(), [depth, &context] { RunDepth(*depth, context); }));
}

}  // namespace

void AddEvalCommand(CLI::App& app, const CommandContext& context) {
  CLI::App* eval = app.add_subcommand("eval", "Score trajectories (ATE, RPE) and depth maps");
  eval->require_subcommand(1);

  auto ate = std::make_shared<AteFlags>();
  CLI::App* ate_cmd = eval->add_subcommand(
      "ate", "Absolute trajectory error (translation), as evo_ape tum GT EST -a / -as");
  ate->options = AddTrajectoryFlags<AteOptions>(ate_cmd, &ate->trajectory);
  ate_cmd->callback(
      NamingFlags(ate->options->Fields(), [ate, &context] { RunAte(*ate, context); }));

  auto rpe = std::make_shared<RpeFlags>();
  CLI::App* rpe_cmd = eval->add_subcommand(
      "rpe", "Relative pose error (translation m, rotation deg), as evo_rpe tum GT EST");
  rpe->options = AddTrajectoryFlags<RpeOptions>(rpe_cmd, &rpe->trajectory);
  rpe_cmd->callback(
      NamingFlags(rpe->options->Fields(), [rpe, &context] { RunRpe(*rpe, context); }));

  AddDepthCommand(eval, context);
}

}  // namespace codedvo::apps
