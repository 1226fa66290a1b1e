// codedvo predict: metric depth from a trained depth net (evaluator/depthnet/prediction.h) for
// every frame of a sequence folder (its coded or AiF images, as the net was trained) or of a
// plain image folder, into pred_depth_<run>/ (EXR and PNG x 5000 per frame) and a run record
// beside it.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/depth_net_flags.h"
#include "apps/flag_checks.h"
#include "core/enum_names.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/run_record.h"
#include "core/sequence_folder.h"
#include "evaluator/depthnet/depthnet_module.h"
#include "evaluator/depthnet/prediction.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

struct PredictFlags {
  fs::path model, in, out;
  std::string run, coded_folder;
  int batch = 1, threads = 0;
  bool quiet = false;
};

// --out, or pred_depth_<run>/ in a sequence folder; run is --run or the model's folder name.
fs::path OutputFolder(const PredictFlags& f, const depthnet::PredictionFrames& frames) {
  if (!f.out.empty()) return f.out;
  if (!frames.sequence_folder)
    throw UsageError("--out: required when --in is not a sequence folder (" + f.in.string() + ")");
  const std::string run =
      f.run.empty() ? fs::absolute(f.model).parent_path().filename().string() : f.run;
  try {
    return SequenceFolder{f.in}.PredDepthFolder(run);
  } catch (const Error& e) {
    throw UsageError(std::string(e.what()) + " (name it with --run)");
  }
}

// <folder>.json beside the folder ("out/" and "out" alike).
fs::path RecordBeside(const fs::path& folder) {
  fs::path normal = folder.lexically_normal();
  if (normal.filename().empty()) normal = normal.parent_path();
  return normal.parent_path() / (normal.filename().string() + ".json");
}

void RunPredict(const PredictFlags& f, const CommandContext& context) {
  const depthnet::DepthNetModule module("predict");
  depthnet::LoadedDepthNet loaded = module.Load(f.model, f.threads);
  depthnet::InputKind input = depthnet::InputKind::kCoded;
  try {
    input =
        ParseEnum(depthnet::kInputKindNames, loaded.info.at("input").get<std::string>(), "input");
  } catch (const nlohmann::json::exception&) {
    ThrowFileError(f.model, "its info does not say which input the net takes");
  }
  const depthnet::PredictionFrames frames =
      depthnet::ListPredictionFrames(f.in, input, f.coded_folder);
  const fs::path out = OutputFolder(f, frames);
  ProgressBar bar("predict", static_cast<int>(frames.images.size()),
                  !f.quiet && StderrIsTerminal());
  const auto start = std::chrono::steady_clock::now();
  int last = 0;
  depthnet::PredictFrames(*loaded.net, frames, out, f.batch, [&](int done) {
    char status[64];
    std::snprintf(status, sizeof status, "%.2f fps", done / std::max(SecondsSince(start), 1e-9));
    bar.SetStatus(status);
    bar.Advance(done - last);
    last = done;
  });
  const double seconds = SecondsSince(start);
  RunRecord record;
  record.stage = "predict";
  record.inputs = {{"model", f.model.string()},
                   {"images", frames.folder.string()},
                   {"input", EnumName(depthnet::kInputKindNames, input)},
                   {"net", loaded.info.value(depthnet::kDepthNetSpecKey, nlohmann::json())},
                   {"epochs_done", loaded.info.value("epochs_done", 0)}};
  record.options = {{"batch", f.batch}, {"threads", f.threads}};
  record.outputs = {out.string()};
  record.stats = {{"frames", frames.images.size()},
                  {"seconds", seconds},
                  {"fps", seconds > 0 ? frames.images.size() / seconds : 0.0}};
  WriteRunRecord(RecordBeside(out), context.command_line, record);
  if (!f.quiet)
    std::printf("predict: %zu frames, %.2f fps -> %s\n", frames.images.size(),
                seconds > 0 ? frames.images.size() / seconds : 0.0, out.string().c_str());
}

}  // namespace

void AddPredictCommand(CLI::App& app, const CommandContext& context) {
  auto f = std::make_shared<PredictFlags>();
  CLI::App* c = app.add_subcommand("predict", "Metric depth maps from a trained depth net");
  c->add_option("--model", f->model, "Trained net: RUN/best.pt or RUN/last.pt")->required();
  c->add_option("--in", f->in, "Sequence folder (its coded or AiF images) or image folder")
      ->required()
      ->type_name("DIR");
  c->add_option("--out", f->out,
                "Folder for <stem>.exr and <stem>.png [default: DIR/pred_depth_<run>/]")
      ->type_name("DIR");
  c->add_option("--run", f->run,
                "The run's name in pred_depth_<run> [default: the model's folder]");
  c->add_option("--coded-folder", f->coded_folder,
                "Codedphasecam-* folder of DIR [default: its only one]");
  c->add_option("--batch", f->batch, "Frames per forward pass")
      ->capture_default_str()
      ->check(IntegerIn(1, 256));
  c->add_option("--threads", f->threads, "libtorch threads [default: one per core]")
      ->check(IntegerIn(1, 1024));
  c->add_flag("--quiet", f->quiet, "No progress bar or summary");
  c->callback([f, &context] { RunPredict(*f, context); });
}

}  // namespace codedvo::apps
