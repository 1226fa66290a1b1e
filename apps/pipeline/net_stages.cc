// The pipeline's train and predict stages; see net_stages.h.
#include "apps/pipeline/net_stages.h"

#include <chrono>

#include "apps/pipeline/content_hash.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/rgbd_frames.h"
#include "core/run_record.h"
#include "core/sequence_folder.h"
#include "evaluator/depthnet/depthnet_module.h"
#include "evaluator/depthnet/prediction.h"
#include "evaluator/depthnet/training_run.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

depthnet::TrainingOptions NetOptions(const PipelineConfig& c, const NetPlan& net,
                                     const std::string& coded_folder) {
  depthnet::TrainingOptions o;
  o.net.unet.width = c.net_width;
  o.net.loss.kind = net.weighted ? depthnet::LossKind::kDepthWeighted : depthnet::LossKind::kL1;
  o.net.learning_rate = c.learning_rate;
  o.net.seed = static_cast<uint64_t>(c.net_seed >= 0 ? c.net_seed : c.seed);
  o.input = net.coded ? depthnet::InputKind::kCoded : depthnet::InputKind::kAif;
  o.coded_folder = net.coded ? coded_folder : "";
  o.batch = c.batch;
  o.epochs = c.epochs;
  o.size = c.crop;
  o.random_crop = c.random_crop;
  o.lr_schedule = c.lr_schedule;
  o.photometric_jitter = c.photometric_jitter;
  o.Check();
  return o;
}

fs::path NetFolder(const PipelineRun& run, const NetPlan& net) {
  return run.out / "nets" / net.name;
}

nlohmann::json TrainingStats(const depthnet::TrainingRunSummary& s) {
  nlohmann::json losses = nlohmann::json::array();
  for (const depthnet::EpochRecord& r : s.log)
    losses.push_back(r.train_loss);
  return {{"epochs", s.log.size()},
          {"epochs_this_run", s.epochs_this_call},
          {"samples_per_epoch", s.samples_per_epoch},
          {"parameters", s.parameters},
          {"train_loss", losses},
          {"train_seconds", s.train_seconds}};
}

// The frames of this run's shard.
depthnet::PredictionFrames ShardOf(const PipelineRun& run, depthnet::PredictionFrames frames) {
  if (run.shard_count == 1) return frames;
  depthnet::PredictionFrames mine = frames;
  mine.stems.clear();
  mine.images.clear();
  for (size_t i = 0; i < frames.stems.size(); ++i)
    if (InShard(frames.stems[i], i, run.shard_index, run.shard_count)) {
      mine.stems.push_back(frames.stems[i]);
      mine.images.push_back(frames.images[i]);
    }
  return mine;
}

}  // namespace

const std::vector<NetPlan>& PaperNets() {
  static const std::vector<NetPlan> nets = {
      {"aif_ldw", "AiF, L_dw", "AiF, $L_{dw}$", false, true},
      {"coded_l1", "Coded, L1", "Coded, $L_1$", true, false},
      {"coded_ldw", "Coded, L_dw", "Coded, $L_{dw}$", true, true}};
  return nets;
}

StageResult TrainStage(const PipelineRun& run, const NetPlan& net,
                       const std::vector<SequencePlan>& train, const std::string& coded_folder,
                       const std::string& upstream_key, const depthnet::DepthNetModule& module,
                       const StageCache& cache) {
  const depthnet::TrainingOptions options = NetOptions(run.config, net, coded_folder);
  ContentHash key;
  key.Add(std::string("train ") + CodedvoVersion());
  key.Add(upstream_key);
  key.Add(depthnet::TrainingOptions::Table().ToJson(options).dump());
  key.Add(std::to_string(run.threads));  // libtorch's sums depend on its thread count.
  const fs::path folder = NetFolder(run, net);
  const std::string name = "train/" + net.name;
  if (run.shard_count > 1 && !cache.Current(name, key.Hex()))
    throw Error(cache.RecordPath(name).string() +
                ": the net is not trained with these settings; a sharded run only predicts "
                "(run `codedvo bench --until train` without --shard first)");
  return cache.Run(name, key.Hex(), {fs::relative(folder, run.out)}, [&] {
    std::vector<fs::path> data;
    for (const SequencePlan& p : train)
      data.push_back(p.folder);
    const depthnet::DepthNetMaker maker = depthnet::MakerFor(module, run.threads);
    depthnet::TrainingHooks hooks;
    hooks.progress_bar = run.progress;
    // A killed run left last.pt (its finished epochs): go on from there.
    const depthnet::TrainingRunSummary s =
        fs::exists(folder / depthnet::kRunLastModel)
            ? depthnet::ResumeTraining(folder, options.epochs, maker, nullptr, hooks)
            : depthnet::StartTraining(options, data, {}, folder, maker, nullptr, hooks);
    return TrainingStats(s);
  });
}

StageResult PredictStage(const PipelineRun& run, const NetPlan& net, const SequencePlan& test,
                         const std::string& coded_folder, const std::string& upstream_key,
                         const depthnet::DepthNetModule& module, const StageCache& cache) {
  const fs::path out = SequenceFolder{test.folder}.PredDepthFolder(net.name);
  ContentHash key;
  key.Add(std::string("predict ") + CodedvoVersion());
  key.Add(upstream_key);
  key.Add(coded_folder);
  return RunFrameStage(
      run, cache, "predict/" + test.name + "/" + net.name, key.Hex(), {fs::relative(out, run.out)},
      [&] {
        const auto start = std::chrono::steady_clock::now();
        depthnet::LoadedDepthNet loaded =
            module.Load(NetFolder(run, net) / depthnet::kRunBestModel, run.threads);
        const depthnet::PredictionFrames frames =
            ShardOf(run, depthnet::ListPredictionFrames(
                             test.folder,
                             net.coded ? depthnet::InputKind::kCoded : depthnet::InputKind::kAif,
                             net.coded ? coded_folder : ""));
        ProgressBar bar("predict " + net.name, static_cast<int>(frames.images.size()),
                        run.progress);
        int last = 0;
        depthnet::PredictFrames(*loaded.net, frames, out, 1, [&](int done) {
          bar.Advance(done - last);
          last = done;
        });
        return nlohmann::json{{"frames", frames.images.size()}, {"seconds", SecondsSince(start)}};
      });
}

}  // namespace codedvo::apps
