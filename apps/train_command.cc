// codedvo train: trains the CodedVO depth net (evaluator/depthnet/training_run.h) on sequence
// folders or CodedVO / NYU folders, validating each epoch with the evaluator's depth metrics,
// into a run folder; --resume continues one. The net runs in the libtorch module
// (evaluator/depthnet/depthnet_module.h), opened only here and in predict.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>
#include <sstream>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/depth_net_flags.h"
#include "apps/flag_checks.h"
#include "apps/flag_names.h"
#include "apps/option_flags.h"
#include "core/error.h"
#include "core/json_fields.h"
#include "core/progress.h"
#include "core/run_record.h"
#include "core/statistics.h"
#include "evaluator/depth_metrics.h"
#include "evaluator/depthnet/depthnet_module.h"
#include "evaluator/depthnet/training_run.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;
using depthnet::TrainingOptions;

struct TrainFlags {
  std::vector<fs::path> data, val;
  fs::path out, config;
  std::string size;
  bool no_flip = false, resume = false, quiet = false;
  int threads = 0;
  std::unique_ptr<OptionFlags<TrainingOptions>> options;
  CLI::App* command = nullptr;
};

// The evaluator's per-frame depth metrics, averaged over frames (the paper's convention).
class EvaluatorScorer final : public depthnet::DepthScorer {
 public:
  void Add(const Image& gt_m, const Image& pred_m, const std::string& context) override {
    frames_.push_back(MetricsFromSums(AccumulateDepth(gt_m, pred_m, options_, context)));
  }
  depthnet::ValidationScores Take() override {
    const DepthMetrics m = MeanOverFrames(frames_);
    frames_.clear();
    return {m.l1, m.l1_lt3, m.delta1};
  }

 private:
  DepthMetricOptions options_;  // 6 m and 3 m, the paper's.
  std::vector<DepthMetrics> frames_;
};

TrainingOptions ResolveOptions(const TrainFlags& f) {
  TrainingOptions o;
  if (!f.config.empty())
    TrainingOptions::Table().ReadJson(ReadJsonFile(f.config.string()), f.config.string(), &o);
  f.options->Apply(&o);
  if (!f.size.empty()) o.size = ParseSizeFlag("--size", f.size);
  if (f.no_flip) o.flip = false;
  o.Check();
  return o;
}

// With --resume the run's config.json decides; only these flags may change.
void CheckResumeFlags(const TrainFlags& f) {
  const std::set<std::string> allowed = {"--out", "--resume", "--epochs", "--threads", "--quiet"};
  for (const CLI::Option* option : f.command->get_options())
    if (option->count() > 0 && !allowed.count(option->get_name()))
      throw UsageError(option->get_name() +
                       ": --resume continues with the run's config.json; only --epochs and "
                       "--threads may be given");
}

void WriteTrainRecord(const TrainFlags& f, const depthnet::TrainingRunSummary& s,
                      const CommandContext& context) {
  const nlohmann::json config = ReadJsonFile((f.out / depthnet::kRunConfigFile).string());
  RunRecord record;
  record.stage = "train";
  record.inputs = {{"data", config.at("data")}, {"val", config.at("val")}, {"resumed", f.resume}};
  record.options = config.at("options");
  record.options["threads"] = f.threads;
  record.outputs = {
      (f.out / depthnet::kRunConfigFile).string(), (f.out / depthnet::kRunLogFile).string(),
      (f.out / depthnet::kRunLastModel).string(), (f.out / depthnet::kRunBestModel).string()};
  const depthnet::EpochRecord* best = nullptr;
  for (const depthnet::EpochRecord& r : s.log)
    if (r.best) best = &r;
  const int64_t samples = int64_t(s.samples_per_epoch) * s.epochs_this_call;
  record.stats = {{"epochs", s.log.size()},
                  {"epochs_this_run", s.epochs_this_call},
                  {"samples_per_epoch", s.samples_per_epoch},
                  {"parameters", s.parameters},
                  {"final_train_loss", s.log.empty() ? 0.0 : s.log.back().train_loss},
                  {"best_epoch", best ? best->epoch : 0},
                  {"best_val", best ? depthnet::ValidationScoresJson(best->val) : nlohmann::json()},
                  {"train_seconds", s.train_seconds},
                  {"step_seconds_median", s.step_seconds.empty() ? 0.0 : Median(s.step_seconds)},
                  {"val_seconds", s.val_seconds},
                  {"samples_per_second", s.train_seconds > 0 ? samples / s.train_seconds : 0.0}};
  WriteRunRecord(f.out / "train.json", context.command_line, record);
}

void RunTrain(const TrainFlags& f, const CommandContext& context) {
  if (f.resume)
    CheckResumeFlags(f);
  else if (f.data.empty())
    throw UsageError("--data: at least one training folder is required (or --resume)");
  const TrainingOptions options = f.resume ? TrainingOptions() : ResolveOptions(f);
  const depthnet::DepthNetModule module("train");
  const depthnet::DepthNetMaker maker = depthnet::MakerFor(module, f.threads);
  EvaluatorScorer scorer;
  depthnet::TrainingHooks hooks;
  hooks.progress_bar = !f.quiet && StderrIsTerminal();
  if (!f.quiet)
    hooks.report = [](const std::string& line) { std::printf("train: %s\n", line.c_str()); };
  TrainingOptions given;  // --epochs, for --resume.
  f.options->Apply(&given);
  const int epochs = f.options->Given("epochs") ? given.epochs : 0;
  const depthnet::TrainingRunSummary summary =
      f.resume ? depthnet::ResumeTraining(f.out, epochs, maker, &scorer, hooks)
               : depthnet::StartTraining(options, f.data, f.val, f.out, maker, &scorer, hooks);
  WriteTrainRecord(f, summary, context);
  if (!f.quiet)
    std::printf("train: %zu epochs, %d samples each -> %s\n", summary.log.size(),
                summary.samples_per_epoch, f.out.string().c_str());
}

}  // namespace

void AddTrainCommand(CLI::App& app, const CommandContext& context) {
  auto f = std::make_shared<TrainFlags>();
  CLI::App* c = app.add_subcommand(
      "train", "Train the CodedVO depth net (U-Net, metric depth from coded or AiF images)");
  f->command = c;
  c->add_option("--data", f->data,
                "Training folder (ours, CodedVO or NYU layout); repeat for several")
      ->type_name("DIR");
  c->add_option("--val", f->val, "Validation folder, scored after every epoch; repeatable")
      ->type_name("DIR");
  c->add_option("--out", f->out, "Run folder: config.json, log.csv, last.pt, best.pt, train.json")
      ->required()
      ->type_name("RUN");
  c->add_flag("--resume", f->resume, "Continue the run in --out from last.pt (with Adam's state)");
  c->add_option("--config", f->config,
                "JSON file of training options (keys as config.json's options); flags override it")
      ->type_name("FILE");
  c->add_option(
       "--size", f->size,
       "Crop of every frame, at the centre unless random_crop, e.g. 640x480 [default: none]")
      ->type_name("WxH");
  c->add_flag("--no-flip", f->no_flip, "No left-right flips (augmentation)");
  c->add_option("--threads", f->threads, "libtorch threads [default: one per core]")
      ->check(IntegerIn(1, 1024));
  c->add_flag("--quiet", f->quiet, "No progress bar or epoch lines");
  f->options = std::make_unique<OptionFlags<TrainingOptions>>(
      c, TrainingOptions::Table(),
      std::set<std::string>{"net.unet.input_channels", "size", "flip"});
  FieldFlags fields = WithLastParts(f->options->Fields());
  fields.push_back({"size", "--size"});
  c->callback(NamingFlags(fields, [f, &context] { RunTrain(*f, context); }));
}

}  // namespace codedvo::apps
