// The benchmark pipeline's stages; see pipeline.h.
#include "apps/pipeline/pipeline.h"

#include <set>

#include "apps/pipeline/content_hash.h"
#include "core/error.h"
#include "core/run_record.h"
#include "core/sequence_folder.h"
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
  renderer::HandheldOptions handheld;
  handheld.seed = static_cast<uint64_t>(run.config.seed);
  ContentHash key;
  key.Add(std::string("render ") + CodedvoVersion());
  key.Add(plan.scene);
  if (fs::is_regular_file(plan.scene)) key.AddFile(plan.scene);
  key.Add(options.ToJson().dump());
  key.Add(renderer::PinholeCamera::Table().ToJson(camera).dump());
  key.Add(renderer::HandheldOptions::Table().ToJson(handheld).dump() + std::to_string(plan.frames));
  const fs::path relative = fs::relative(plan.folder, run.out);
  return cache.Run("render/" + plan.name, key.Hex(), {relative}, [&] {
    const renderer::PathTracer tracer(scene, options);
    const Trajectory poses = renderer::LoadTrajectory({"builtin:handheld", plan.frames, handheld},
                                                      scene, tracer.caster());
    renderer::SequenceOptions sequence;
    sequence.out_dir = plan.folder;
    sequence.resume = true;  // A killed stage resumes from its finished frames.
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

StageResult CodeStage(const PipelineRun& run, const SequencePlan& plan, const optics::PsfBank& bank,
                      const StageCache& cache) {
  const std::string folder = CodedFolderName(bank.DepthCount(), run.config.model);
  ContentHash key;
  key.Add(std::string("code ") + CodedvoVersion());
  key.AddFile(BankPath(run));
  key.Add(run.config.model);
  // The rendering alone: not what later stages write into the folder (coded images of any
  // bank or model, predicted depth, trajectories).
  key.AddTree(plan.folder, {"Codedphasecam-", "pred_depth_", "trajectories"});
  const fs::path relative = fs::relative(plan.folder, run.out) / folder;
  // One stage per coded folder, so that a sequence coded with both models keeps both.
  return cache.Run("code/" + plan.name + "/" + folder, key.Hex(), {relative}, [&] {
    optics::BatchCodeOptions batch;
    batch.dataset = plan.folder;
    batch.threads = run.threads;
    batch.progress = run.progress;
    optics::CodeFrameOptions frame;
    frame.simulation.model = optics::ParseCodingModel(run.config.model);
    const optics::BatchCodeResult r = optics::CodeDataset(bank, batch, frame);
    if (!r.failures.empty())
      throw Error("bench: code/" + plan.name + "/" + folder + ": " + r.failures.front().error +
                  " (frame " + r.failures.front().frame + ")");
    return r.StatsJson();
  });
}

}  // namespace

std::vector<SequencePlan> PlanSequences(const PipelineRun& run) {
  std::vector<SequencePlan> plans;
  std::set<std::string> names;
  const auto add = [&](const std::string& scene, const std::string& role, int frames) {
    SequencePlan p{role + "_" + SceneName(scene), scene, frames, {}};
    p.folder = run.out / "sequences" / p.name;
    if (!names.insert(p.name).second)
      throw Error("bench: scene '" + scene + "' gives sequence " + p.name +
                  " a second time (two scenes of one name in scenes." + role + ")");
    plans.push_back(p);
  };
  for (const std::string& s : run.config.train_scenes)
    add(s, "train", run.config.train_frames);
  for (const std::string& s : run.config.test_scenes)
    add(s, "test", run.config.test_frames);
  return plans;
}

std::vector<StageResult> RunPipeline(const PipelineRun& run,
                                     const std::function<void(const StageResult&)>& on_stage) {
  run.config.Check();
  const std::vector<SequencePlan> plans = PlanSequences(run);
  optics::BankSource source;
  source.bank = BankPath(run).string();
  const optics::PsfBank bank = optics::ResolveBank(source, optics::OpticsOptions());
  const StageCache cache(run.out);
  std::vector<StageResult> results;
  const auto record = [&](StageResult r) {
    on_stage(r);
    results.push_back(std::move(r));
  };
  for (const SequencePlan& p : plans)
    record(RenderStage(run, p, bank, cache));
  for (const SequencePlan& p : plans)
    record(CodeStage(run, p, bank, cache));
  return results;
}

}  // namespace codedvo::apps
