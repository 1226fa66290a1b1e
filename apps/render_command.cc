// codedvo render: renders a scene (glTF file or builtin:NAME) along a trajectory (TUM file or
// builtin:handheld) into a sequence folder; see renderer/README.md.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/flag_names.h"
#include "core/depth_layers.h"
#include "core/error.h"
#include "core/progress.h"
#include "core/run_record.h"
#include "core/trajectory.h"
#include "renderer/handheld_trajectory.h"
#include "renderer/path_tracer.h"
#include "renderer/sequence_writer.h"
#include "renderer/trajectory_source.h"
#include "scenes/builtin_scenes.h"

namespace codedvo::apps {
namespace {

struct RenderFlags {
  std::string scene;
  scenes::SceneSourceOptions scene_options;
  std::string trajectory;
  int frames = 0;
  renderer::HandheldOptions handheld;
  renderer::PinholeCamera camera;
  renderer::RenderOptions render;
  renderer::SequenceOptions sequence;
  std::string shard = "0/1";
  double environment = 0.0;
  bool environment_given = false;
  std::vector<double> depths_m;
  double depth_min_m = 0.5;
  double depth_max_m = 6.0;
  int depth_count = 27;
  bool no_layers = false;
  bool quiet = false;
};

// "i/N" -> (i, N), 0 <= i < N. Throws naming the flag and value otherwise.
void ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    size_t used_i = 0, used_n = 0;
    *index = std::stoi(text.substr(0, slash), &used_i);
    *count = std::stoi(text.substr(slash + 1), &used_n);
    if (used_i != slash || used_n != text.size() - slash - 1) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw Error("--shard '" + text + "': expected i/N, e.g. 0/8");
  }
  if (*count < 1 || *index < 0 || *index >= *count)
    throw Error("--shard '" + text + "': need 0 <= i < N");
}

// camera.json's source: how the frames are made (the renderer adds its options).
nlohmann::json SourceJson(const RenderFlags& f) {
  nlohmann::json description = {{"generator", "codedvo render"},
                                {"scene", f.scene},
                                {"scene_seed", f.scene_options.seed},
                                {"scene_scale", f.scene_options.scale},
                                {"trajectory", f.trajectory}};
  if (f.trajectory == "builtin:handheld")
    description["trajectory_options"] = {{"seed", f.handheld.seed},
                                         {"fps", f.handheld.fps},
                                         {"speed_mps", f.handheld.speed_mps},
                                         {"clearance_m", f.handheld.clearance_m}};
  return description;
}

RunRecord RenderRecord(const RenderFlags& f, const renderer::SequenceStats& stats) {
  RunRecord record;
  record.stage = "render";
  record.inputs = {{"scene", f.scene}, {"trajectory", f.trajectory}};
  record.options = {{"camera", f.camera.Intrinsics().ToJson()},
                    {"render", f.render.ToJson()},
                    {"exposure", f.sequence.exposure},
                    {"shard", f.shard},
                    {"resume", f.sequence.resume}};
  record.outputs = {f.sequence.out_dir.string()};
  record.stats = {{"frames", stats.frames},
                  {"shard_frames", stats.shard_frames},
                  {"rendered", stats.rendered},
                  {"skipped", stats.skipped},
                  {"seconds", stats.seconds},
                  {"seconds_per_frame", stats.rendered ? stats.seconds / stats.rendered : 0.0},
                  {"rays", stats.rays},
                  {"mrays_per_s", stats.seconds > 0 ? stats.rays / stats.seconds / 1e6 : 0.0},
                  {"depth", stats.depth.ToJson()}};
  return record;
}

void RunRender(RenderFlags f, const CommandContext& context) {
  ParseShard(f.shard, &f.sequence.shard_index, &f.sequence.shard_count);
  f.sequence.progress = !f.quiet && StderrIsTerminal();
  const scenes::Scene scene = scenes::LoadSceneSource(f.scene, f.scene_options);
  for (const std::string& w : scene.warnings)
    std::fprintf(stderr, "codedvo: warning: %s\n", w.c_str());
  if (!f.environment_given && !scene.HasLights()) {
    f.environment = 1.0;
    std::fprintf(stderr, "codedvo: warning: %s has no lights; using --environment 1\n",
                 f.scene.c_str());
  }
  f.render.environment = {static_cast<float>(f.environment), static_cast<float>(f.environment),
                          static_cast<float>(f.environment)};
  // The bank's depth samples: layers/ (unless --no-layers) and the run record's occupancy.
  f.sequence.statistics_depths_m =
      f.depths_m.empty() ? LinspaceDepthsM(f.depth_min_m, f.depth_max_m, f.depth_count)
                         : f.depths_m;
  if (!f.no_layers) f.render.layer_depths_m = f.sequence.statistics_depths_m;
  f.camera.Check();
  const renderer::PathTracer tracer(scene, f.render);
  const Trajectory poses =
      renderer::LoadTrajectory({f.trajectory, f.frames, f.handheld}, scene, tracer.caster());
  const renderer::SequenceStats stats =
      renderer::RenderSequence(tracer, f.camera, poses, f.sequence, SourceJson(f));
  const RunRecord record = RenderRecord(f, stats);
  const std::string name = f.sequence.shard_count == 1
                               ? "render.json"
                               : "render_shard_" + std::to_string(f.sequence.shard_index) + "_of_" +
                                     std::to_string(f.sequence.shard_count) + ".json";
  WriteRunRecord(f.sequence.out_dir / name, context.command_line, record);
  if (!f.quiet)
    std::printf("rendered %d frame(s), skipped %d, shard %s: %s (%.2f s/frame, %.1f Mrays/s)\n",
                stats.rendered, stats.skipped, f.shard.c_str(), f.sequence.out_dir.string().c_str(),
                stats.rendered ? stats.seconds / stats.rendered : 0.0,
                stats.seconds > 0 ? stats.rays / stats.seconds / 1e6 : 0.0);
}

}  // namespace

void AddRenderCommand(CLI::App& app, const CommandContext& context) {
  auto f = std::make_shared<RenderFlags>();
  CLI::App* c =
      app.add_subcommand("render", "Path-trace a scene along a trajectory into a sequence folder");
  c->add_option("--scene", f->scene, "builtin:livingroom|diningroom|corridor or a .gltf/.glb file")
      ->required();
  c->add_option("--scale", f->scene_options.scale, "Metres per glTF unit (0.001 for mm)")
      ->capture_default_str();
  c->add_option("--scene-seed", f->scene_options.seed, "Seed of builtin scenes")
      ->capture_default_str();
  c->add_option("--trajectory", f->trajectory, "TUM file (camera-to-world) or builtin:handheld")
      ->required();
  c->add_option("--frames", f->frames, "Frames to render (TUM: first N poses, 0 = all)")
      ->capture_default_str();
  c->add_option("--fps", f->handheld.fps, "builtin:handheld frame rate")->capture_default_str();
  c->add_option("--speed-mps", f->handheld.speed_mps, "builtin:handheld walking speed")
      ->capture_default_str();
  c->add_option("--clearance-m", f->handheld.clearance_m, "builtin:handheld distance to geometry")
      ->capture_default_str();
  c->add_option("--trajectory-seed", f->handheld.seed, "builtin:handheld seed")
      ->capture_default_str();
  c->add_option("--spp", f->render.spp, "Samples per pixel")->capture_default_str();
  c->add_option("--seed", f->render.seed, "Global sampling seed")->capture_default_str();
  c->add_option("--threads", f->render.threads, "Worker threads (0 = all cores)")
      ->capture_default_str();
  c->add_option("--max-bounces", f->render.max_bounces, "Longest path")->capture_default_str();
  c->add_option("--width", f->camera.width, "Image width")->capture_default_str();
  c->add_option("--height", f->camera.height, "Image height")->capture_default_str();
  c->add_option("--fx", f->camera.fx, "Focal length x (px)")->capture_default_str();
  c->add_option("--fy", f->camera.fy, "Focal length y (px)")->capture_default_str();
  c->add_option("--cx", f->camera.cx, "Principal point x (px)")->capture_default_str();
  c->add_option("--cy", f->camera.cy, "Principal point y (px)")->capture_default_str();
  c->add_option("--guard", f->camera.guard_px, "Guard band in pixels (linear/, layers/ padded)")
      ->capture_default_str();
  c->add_option("--exposure", f->sequence.exposure, "rgb/ = sRGB(exposure * linear)")
      ->capture_default_str();
  c->add_option("--environment", f->environment,
                "Radiance of escaping rays (default 0; 1 if the scene has no lights)")
      ->each([f](const std::string&) { f->environment_given = true; });
  c->add_option("--depths-m", f->depths_m, "PSF-bank depth samples (overrides min/max/count)")
      ->delimiter(',');
  c->add_option("--depth-min-m", f->depth_min_m, "Nearest depth sample")->capture_default_str();
  c->add_option("--depth-max-m", f->depth_max_m, "Farthest depth sample")->capture_default_str();
  c->add_option("--depth-count", f->depth_count, "Number of depth samples")->capture_default_str();
  c->add_flag("--no-layers", f->no_layers, "Do not write layers/");
  c->add_flag("--diffuse-only", f->render.diffuse_only, "Render every material as Lambert");
  c->add_option("--shard", f->shard, "Render frames i, i+N, ... (i/N)")->capture_default_str();
  c->add_flag("--resume", f->sequence.resume, "Skip frames whose files all exist");
  c->add_flag("--quiet", f->quiet, "No progress bar or summary");
  c->add_option("--out", f->sequence.out_dir, "Output sequence folder")->required();
  // The fields the renderer's messages name that a flag sets (flag_names.h).
  const FieldFlags fields = {
      {"scale", "--scale"}, {"spp", "--spp"},        {"max_bounces", "--max-bounces"},
      {"fx", "--fx"},       {"fy", "--fy"},          {"cx", "--cx"},
      {"cy", "--cy"},       {"guard_px", "--guard"}, {"exposure", "--exposure"}};
  c->callback(NamingFlags(fields, [f, &context] { RunRender(*f, context); }));
}

}  // namespace codedvo::apps
