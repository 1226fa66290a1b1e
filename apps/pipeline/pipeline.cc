// The benchmark pipeline's stages; see pipeline.h.
#include "apps/pipeline/pipeline.h"

#include <algorithm>
#include <cctype>
#include <map>
#include <optional>
#include <set>

#include "apps/pipeline/content_hash.h"
#include "apps/pipeline/figures.h"
#include "apps/pipeline/net_stages.h"
#include "apps/pipeline/peer_stage.h"
#include "apps/pipeline/tables.h"
#include "apps/pipeline/track_stages.h"
#include "core/atomic_file.h"
#include "core/error.h"
#include "core/run_record.h"
#include "core/sequence_folder.h"
#include "evaluator/datasets.h"
#include "evaluator/depthnet/depthnet_module.h"
#include "optics/bank_source.h"
#include "optics/batch_coder.h"
#include "optics/psf_bank.h"
#include "renderer/path_tracer.h"
#include "renderer/sequence_writer.h"
#include "renderer/trajectory_source.h"
#include "scenes/builtin_scenes.h"

namespace codedvo::apps {
namespace {

namespace fs = std::filesystem;

// Stage name -> key, for the stages that read a stage's outputs.
using StageKeys = std::map<std::string, std::string>;

// The sequence name of a scene: the builtin's name or the file's stem.
std::string SceneName(const std::string& scene) {
  const std::string builtin = "builtin:";
  if (scene.rfind(builtin, 0) == 0) return scene.substr(builtin.size());
  return fs::path(scene).stem().string();
}

fs::path BankPath(const PipelineRun& run) {
  return run.config.bank.empty() ? run.shared / "reference/codedvo/phasecam-psfs-27.npy"
                                 : fs::path(run.config.bank);
}

// The bank as the stages see it: its file and the pitch its kernels are resampled to.
void AddBank(const PipelineRun& run, ContentHash* key) {
  key->AddFile(BankPath(run));
  key->Add("pixel pitch ratio " + nlohmann::json(run.config.pixel_pitch_ratio).dump());
}

// ICL-NUIM's camera (481.2, 480 px at 640 x 480) scaled to the run's size, with a guard band of
// the bank's kernel radius so that coding sees real pixels beyond the image edge.
renderer::PinholeCamera RunCamera(const PipelineConfig& c, const optics::PsfBank& bank) {
  renderer::PinholeCamera camera;
  camera.width = c.width;
  camera.height = c.height;
  camera.fx = 481.2 * c.width / 640.0;
  camera.fy = 480.0 * c.height / 480.0;
  camera.cx = (c.width - 1) / 2.0;
  camera.cy = (c.height - 1) / 2.0;
  camera.guard_px = bank.kernel_size / 2 + 1;
  camera.Check();
  return camera;
}

renderer::RenderOptions RunRenderOptions(const PipelineRun& run, const scenes::Scene& scene,
                                         const optics::PsfBank& bank) {
  renderer::RenderOptions o;
  o.spp = run.config.spp;
  o.seed = static_cast<uint64_t>(run.config.seed);
  o.denoise = run.config.denoise;
  o.material_model = renderer::MaterialModel::kBlender;
  o.layer_depths_m = bank.depths_m;
  o.threads = run.threads;
  // As `codedvo render`: a scene without lights is lit by a white sky.
  const float sky = scene.HasLights() ? 0.0f : 1.0f;
  o.environment = {sky, sky, sky};
  return o;
}

StageResult RenderStage(const PipelineRun& run, const SequencePlan& plan,
                        const optics::PsfBank& bank, const StageCache& cache) {
  const scenes::Scene scene =
      scenes::LoadSceneSource(plan.scene, {static_cast<uint64_t>(run.config.seed), 1.0});
  const renderer::RenderOptions options = RunRenderOptions(run, scene, bank);
  const renderer::PinholeCamera camera = RunCamera(run.config, bank);
  const renderer::HandheldOptions handheld = run.config.Handheld(plan.Training());
  ContentHash key;
  key.Add(std::string("render ") + CodedvoVersion());
  key.Add(plan.scene);
  if (fs::is_regular_file(plan.scene)) key.AddFile(plan.scene);
  key.Add(options.ToJson().dump());
  key.Add(renderer::PinholeCamera::Table().ToJson(camera).dump());
  key.Add(renderer::HandheldOptions::Table().ToJson(handheld).dump() + std::to_string(plan.frames));
  const fs::path relative = fs::relative(plan.folder, run.out);
  return RunFrameStage(run, cache, "render/" + plan.name, key.Hex(), {relative}, [&] {
    const renderer::PathTracer tracer(scene, options);
    const Trajectory poses = renderer::LoadTrajectory({"builtin:handheld", plan.frames, handheld},
                                                      scene, tracer.caster());
    renderer::SequenceOptions sequence;
    sequence.out_dir = plan.folder;
    sequence.resume = true;  // A killed stage resumes from its finished frames.
    sequence.shard_index = run.shard_index;
    sequence.shard_count = run.shard_count;
    sequence.progress = run.progress;
    sequence.statistics_depths_m = bank.depths_m;
    const nlohmann::json source = {{"generator", "codedvo bench"},
                                   {"scene", plan.scene},
                                   {"scene_seed", run.config.seed},
                                   {"trajectory", "builtin:handheld"}};
    const renderer::SequenceStats s =
        renderer::RenderSequence(tracer, camera, poses, sequence, source);
    return nlohmann::json{{"frames", s.frames},
                          {"rendered", s.rendered},
                          {"skipped", s.skipped},
                          {"seconds", s.seconds},
                          {"rays", s.rays}};
  });
}

// A view of a dataset's sequence under OUT/datasets/<name>/: links to its rgb/ and depth/ and
// copies of its index files, so that the later stages write there and never into the dataset.
// Its key hashes the dataset's files (not what the pipeline writes into a view).
StageResult LinkStage(const PipelineRun& run, const SequencePlan& plan, const StageCache& cache) {
  ContentHash key;
  key.Add(std::string("link ") + CodedvoVersion());
  key.Add(fs::absolute(plan.dataset).lexically_normal().string());
  key.AddTree(plan.dataset, {"Codedphasecam-", "pred_depth_", "trajectories"});
  return cache.Run("link/" + plan.name, key.Hex(), {fs::relative(plan.folder, run.out)}, [&] {
    CreateFolder(plan.folder);
    for (const char* folder : {"rgb", "depth"}) {
      const fs::path target = fs::absolute(plan.dataset / folder);
      if (!fs::is_directory(target)) ThrowFileError(target, "folder not found (ICL-NUIM's layout)");
      fs::remove(plan.folder / folder);
      fs::create_directory_symlink(target, plan.folder / folder);
    }
    for (const char* file : {"associations.txt", "groundtruth.txt", "rgb.txt", "depth.txt"})
      if (fs::exists(plan.dataset / file))
        WriteTextFileAtomically(plan.folder / file, ReadTextFile(plan.dataset / file));
    const EvalDataset d = OpenEvalDataset(plan.folder, DatasetKind::kIclNuim);
    ReadDatasetGroundTruth(d);  // Tracking needs it: fail here, naming the file.
    return nlohmann::json{{"dataset", plan.dataset.string()}, {"frames", d.listing.frames.size()}};
  });
}

StageResult CodeStage(const PipelineRun& run, const SequencePlan& plan, const optics::PsfBank& bank,
                      const StageKeys& keys, const StageCache& cache) {
  const std::string folder = CodedFolderName(bank.DepthCount(), run.config.model);
  ContentHash key;
  key.Add(std::string("code ") + CodedvoVersion());
  AddBank(run, &key);
  key.Add(run.config.model);
  // The rendering alone: not what later stages write into the folder (coded images of any
  // bank or model, predicted depth, trajectories). A dataset's view: its link stage's key.
  if (plan.dataset.empty())
    key.AddTree(plan.folder, {"Codedphasecam-", "pred_depth_", "trajectories"});
  else
    key.Add(keys.at(plan.OriginStage()));
  const fs::path relative = fs::relative(plan.folder, run.out) / folder;
  // One stage per coded folder, so that a sequence coded with both models keeps both.
  return RunFrameStage(run, cache, "code/" + plan.name + "/" + folder, key.Hex(), {relative}, [&] {
    optics::BatchCodeOptions batch;
    batch.dataset = plan.folder;
    batch.threads = run.threads;
    batch.progress = run.progress;
    batch.shard_index = run.shard_index;
    batch.shard_count = run.shard_count;
    optics::CodeFrameOptions frame;
    frame.simulation.model = optics::ParseCodingModel(run.config.model);
    const optics::BatchCodeResult r = optics::CodeDataset(bank, batch, frame);
    if (!r.failures.empty())
      throw Error("bench: code/" + plan.name + "/" + folder + ": " + r.failures.front().error +
                  " (frame " + r.failures.front().frame + ")");
    return r.StatsJson();
  });
}

// One key from several.
std::string Chain(const std::vector<std::string>& parts) {
  ContentHash hash;
  for (const std::string& p : parts)
    hash.Add(p);
  return hash.Hex();
}

// The key of the images a net reads from sequences: their renderings, and their coded folder.
std::string InputKeys(const StageKeys& keys, const std::vector<SequencePlan>& sequences,
                      bool coded_input, const std::string& coded) {
  std::vector<std::string> parts;
  for (const SequencePlan& p : sequences) {
    parts.push_back(keys.at(p.OriginStage()));
    if (coded_input) parts.push_back(keys.at("code/" + p.name + "/" + coded));
  }
  return Chain(parts);
}

// What tracking test with method reads: the images, and the net's depth.
std::string TrackInputKey(const StageKeys& keys, const SequencePlan& test, const TrackMethod& m,
                          const std::string& coded) {
  std::vector<std::string> parts = {InputKeys(keys, {test}, m.coded, coded)};
  if (!m.net.empty()) parts.push_back(keys.at("predict/" + test.name + "/" + m.net));
  return Chain(parts);
}

// Every score stage's key, in the pipeline's order.
std::string ScoreKeys(const StageKeys& keys, const std::vector<SequencePlan>& test) {
  std::vector<std::string> parts;
  for (const SequencePlan& t : test)
    for (const TrackMethod& m : TrackMethods())
      parts.push_back(keys.at(ScoreStageName(t, m)));
  return Chain(parts);
}

StageResult TablesStage(const PipelineRun& run, const std::vector<SequencePlan>& test,
                        const StageKeys& keys, const StageCache& cache) {
  const std::string key = Chain({std::string("tables ") + CodedvoVersion(), ScoreKeys(keys, test)});
  return cache.Run("tables", key, {"tables.md", "tables.tex", "results.csv"}, [&] {
    TableInput input;
    input.trials = run.config.trials;
    for (const SequencePlan& t : test) {
      input.datasets.push_back(t.name);
      for (const TrackMethod& m : TrackMethods()) {
        const std::string name = ScoreStageName(t, m);
        const nlohmann::json record = nlohmann::json::parse(ReadTextFile(cache.RecordPath(name)));
        input.cells.push_back({t.name, m.name,
                               fs::relative(cache.RecordPath(name), run.out).generic_string(),
                               record.at("stats")});
      }
    }
    const TablesText text = FormatTables(input);
    WriteTextFileAtomically(run.out / "tables.md", text.markdown);
    WriteTextFileAtomically(run.out / "tables.tex", text.latex);
    WriteTextFileAtomically(run.out / "results.csv", text.csv);
    return nlohmann::json{{"claims", text.claims}};
  });
}

StageResult FiguresStage(const PipelineRun& run, const std::vector<SequencePlan>& test,
                         const std::string& coded, const optics::PsfBank& bank,
                         const StageKeys& keys, const StageCache& cache) {
  ContentHash key;
  key.Add(std::string("figures ") + CodedvoVersion());
  key.Add(ScoreKeys(keys, test));
  AddBank(run, &key);
  return cache.Run("figures", key.Hex(), {"figures"}, [&] {
    CreateFolder(run.out / "figures");
    nlohmann::json files = nlohmann::json::array();
    for (const fs::path& f : WriteFigures(run, test, coded, bank, cache))
      files.push_back(f.generic_string());
    return nlohmann::json{{"figures", files}};
  });
}

}  // namespace

namespace {

// A folder's name as a sequence name: "lr kt0" -> "lr_kt0".
std::string FolderName(const fs::path& folder) {
  std::string name = fs::absolute(folder).lexically_normal().filename().string();
  if (name.empty())
    name = fs::absolute(folder).lexically_normal().parent_path().filename().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
  return name;
}

// The ICL-NUIM sequences of --dataset: the folder itself if it holds associations.txt, else its
// subfolders that do, by name.
std::vector<fs::path> DatasetSequences(const fs::path& dataset) {
  if (!fs::is_directory(dataset)) ThrowFileError(dataset, "--dataset folder not found");
  if (fs::exists(dataset / "associations.txt")) return {dataset};
  std::vector<fs::path> sequences;
  for (const fs::directory_entry& e : fs::directory_iterator(dataset))
    if (e.is_directory() && fs::exists(e.path() / "associations.txt"))
      sequences.push_back(e.path());
  std::sort(sequences.begin(), sequences.end());
  if (sequences.empty())
    ThrowFileError(dataset,
                   "no ICL-NUIM sequence here (a folder with associations.txt, rgb/, depth/ and "
                   "groundtruth.txt, or a folder of such folders)");
  return sequences;
}

}  // namespace

std::vector<SequencePlan> PlanSequences(const PipelineRun& run) {
  std::vector<SequencePlan> plans;
  std::set<std::string> names;
  const auto add = [&](const std::string& scene, const std::string& role, int frames) {
    SequencePlan p{role + "_" + SceneName(scene), scene, frames, {}, {}};
    p.folder = run.out / "sequences" / p.name;
    if (!names.insert(p.name).second)
      throw Error("bench: scene '" + scene + "' gives sequence " + p.name +
                  " a second time (two scenes of one name in scenes." + role + ")");
    plans.push_back(p);
  };
  for (const std::string& s : run.config.train_scenes)
    add(s, "train", run.config.train_frames);
  if (run.dataset.empty()) {
    for (const std::string& s : run.config.test_scenes)
      add(s, "test", run.config.test_frames);
    return plans;
  }
  for (const fs::path& d : DatasetSequences(run.dataset)) {
    SequencePlan p{"test_" + FolderName(d), "", 0, run.out / "datasets" / ("test_" + FolderName(d)),
                   d};
    if (!names.insert(p.name).second)
      throw Error("bench: dataset sequence " + d.string() + " gives sequence " + p.name +
                  " a second time");
    plans.push_back(p);
  }
  return plans;
}

namespace {

// The stages of one run, in order, each phase up to run.until.
class Runner {
 public:
  Runner(const PipelineRun& run, const std::function<void(const StageResult&)>& on_stage)
      : run_(run), on_stage_(on_stage), cache_(run.out) {}

  std::vector<StageResult> Run() {
    run_.config.Check();
    if (std::find(kPipelineStages.begin(), kPipelineStages.end(), run_.until) ==
        kPipelineStages.end())
      throw Error("bench: --until '" + run_.until +
                  "' is not a stage (render, code, train, predict, track, score, tables, "
                  "figures)");
    if (run_.shard_count > 1 && run_.until != "render" && run_.until != "code" &&
        run_.until != "predict")
      throw Error(
          "bench: --shard runs the frame-parallel stages only: give --until render, code "
          "or predict (then run the rest without --shard)");
    for (const SequencePlan& p : PlanSequences(run_))
      (p.Training() ? train_ : test_).push_back(p);
    optics::BankSource source;
    source.bank = BankPath(run_).string();
    source.pixel_pitch_ratio = run_.config.pixel_pitch_ratio;
    bank_ = optics::ResolveBank(source, optics::OpticsOptions());
    coded_ = CodedFolderName(bank_.DepthCount(), run_.config.model);
    // Opened first, so that a build without libtorch stops before the long stages.
    if (Upto("train")) module_.emplace("bench");
    RenderAndCode();
    if (Upto("train")) TrainAndPredict();
    if (Upto("track")) TrackAndScore();
    if (Upto("tables")) Record(TablesStage(run_, test_, keys_, cache_));
    if (Upto("figures")) Record(FiguresStage(run_, test_, coded_, bank_, keys_, cache_));
    return std::move(results_);
  }

 private:
  bool Upto(const std::string& stage) const {
    const auto at = [](const std::string& name) {
      return std::find(kPipelineStages.begin(), kPipelineStages.end(), name) -
             kPipelineStages.begin();
    };
    return at(stage) <= at(run_.until);
  }

  void Record(StageResult r) {
    keys_[r.name] = r.key;
    on_stage_(r);
    results_.push_back(std::move(r));
  }

  std::vector<SequencePlan> All() const {
    std::vector<SequencePlan> all = train_;
    all.insert(all.end(), test_.begin(), test_.end());
    return all;
  }

  void RenderAndCode() {
    for (const SequencePlan& p : All())
      Record(p.dataset.empty() ? RenderStage(run_, p, bank_, cache_) : LinkStage(run_, p, cache_));
    if (!Upto("code")) return;
    for (const SequencePlan& p : All())
      Record(CodeStage(run_, p, bank_, keys_, cache_));
  }

  void TrainAndPredict() {
    for (const NetPlan& net : PaperNets())
      Record(TrainStage(run_, net, train_, coded_, InputKeys(keys_, train_, net.coded, coded_),
                        *module_, cache_));
    if (!Upto("predict")) return;
    for (const SequencePlan& t : test_)
      for (const NetPlan& net : PaperNets()) {
        const std::string upstream =
            Chain({keys_.at("train/" + net.name), InputKeys(keys_, {t}, net.coded, coded_)});
        Record(PredictStage(run_, net, t, coded_, upstream, *module_, cache_));
      }
  }

  void TrackAndScore() {
    for (const SequencePlan& t : test_)
      for (const TrackMethod& m : TrackMethods())
        Record(TrackStage(run_, m, t, coded_, TrackInputKey(keys_, t, m, coded_), cache_));
    const std::optional<PeerTracker> peer = FindPeer(run_);
    if (peer)
      for (const SequencePlan& t : test_)
        for (const TrackMethod& m : TrackMethods())
          Record(PeerStage(run_, *peer, m, t, coded_, TrackInputKey(keys_, t, m, coded_), cache_));
    if (!Upto("score")) return;
    for (const SequencePlan& t : test_)
      for (const TrackMethod& m : TrackMethods()) {
        const std::string stage = t.name + "/" + m.name;
        std::vector<std::string> upstream = {keys_.at("track/" + stage),
                                             TrackInputKey(keys_, t, m, coded_)};
        if (peer) upstream.push_back(keys_.at("orbslam2/" + stage));
        Record(ScoreStage(run_, m, t, peer.has_value(), Chain(upstream), cache_));
      }
  }

  const PipelineRun& run_;
  const std::function<void(const StageResult&)>& on_stage_;
  const StageCache cache_;
  std::vector<SequencePlan> train_, test_;
  optics::PsfBank bank_;
  std::string coded_;
  std::optional<depthnet::DepthNetModule> module_;
  StageKeys keys_;
  std::vector<StageResult> results_;
};

}  // namespace

StageResult RunFrameStage(const PipelineRun& run, const StageCache& cache, const std::string& name,
                          const std::string& key, const std::vector<fs::path>& outputs,
                          const std::function<nlohmann::json()>& body) {
  if (run.shard_count == 1) return cache.Run(name, key, outputs, body);
  return cache.RunShard(name, key, body);
}

std::vector<StageResult> RunPipeline(const PipelineRun& run,
                                     const std::function<void(const StageResult&)>& on_stage) {
  return Runner(run, on_stage).Run();
}

}  // namespace codedvo::apps
