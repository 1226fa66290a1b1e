// codedvo scene: inspect or export scenes. `scene info SRC` prints counts and bounds;
// `scene export SRC OUT.glb` writes a builtin or glTF scene as binary glTF (Blender opens it).
#include <cstdio>
#include <filesystem>
#include <memory>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "apps/flag_names.h"
#include "core/atomic_file.h"
#include "core/run_record.h"
#include "scenes/builtin_scenes.h"
#include "scenes/gltf_writer.h"

namespace codedvo::apps {
namespace {

struct SceneFlags {
  std::string source;
  std::filesystem::path out;
  scenes::SceneSourceOptions options;
};

scenes::Scene Load(const SceneFlags& flags) {
  scenes::Scene scene = scenes::LoadSceneSource(flags.source, flags.options);
  for (const std::string& w : scene.warnings)
    std::fprintf(stderr, "codedvo: warning: %s\n", w.c_str());
  return scene;
}

nlohmann::json Summary(const scenes::Scene& scene) {
  scenes::Vec3f lo, hi;
  scene.Bounds(&lo, &hi);
  return {{"triangles", scene.triangles.size()}, {"vertices", scene.positions.size()},
          {"materials", scene.materials.size()}, {"textures", scene.textures.size()},
          {"lights", scene.lights.size()},       {"bounds_min_m", {lo.x, lo.y, lo.z}},
          {"bounds_max_m", {hi.x, hi.y, hi.z}}};
}

void AddSourceFlags(CLI::App* command, SceneFlags* flags) {
  command->add_option("source", flags->source, "builtin:NAME or a .gltf/.glb file")->required();
  command->add_option("--seed", flags->options.seed, "Seed of builtin scenes")
      ->capture_default_str();
  command->add_option("--scale", flags->options.scale, "Metres per glTF unit (0.001 for mm)")
      ->capture_default_str();
}

}  // namespace

void AddSceneCommand(CLI::App& app, const CommandContext& context) {
  CLI::App* scene = app.add_subcommand("scene", "Inspect or export scenes (glTF or builtin:NAME)");
  scene->require_subcommand(1);

  auto info = std::make_shared<SceneFlags>();
  CLI::App* info_cmd = scene->add_subcommand("info", "Print a scene's counts and bounds as JSON");
  AddSourceFlags(info_cmd, info.get());
  const FieldFlags fields = {{"scale", "--scale"}};
  info_cmd->callback(
      NamingFlags(fields, [info] { std::printf("%s\n", Summary(Load(*info)).dump(2).c_str()); }));

  auto exp = std::make_shared<SceneFlags>();
  CLI::App* exp_cmd = scene->add_subcommand("export", "Write a scene as binary glTF (.glb)");
  AddSourceFlags(exp_cmd, exp.get());
  exp_cmd->add_option("out", exp->out, "Output .glb file")->required();
  exp_cmd->callback(NamingFlags(fields, [exp, &context] {
    const scenes::Scene s = Load(*exp);
    AtomicFileSet outputs;  // The .glb and its record are committed together.
    outputs.Write(exp->out, [&](const std::filesystem::path& temp) { scenes::WriteGlb(s, temp); });
    RunRecord record;
    record.stage = "scene export";
    record.inputs = {{"scene", exp->source}};
    record.options = {{"seed", exp->options.seed}, {"scale", exp->options.scale}};
    record.outputs = {exp->out.string()};
    record.stats = Summary(s);
    std::filesystem::path rec = exp->out;
    rec.replace_extension(".json");
    outputs.Write(rec, [&](const std::filesystem::path& temp) {
      WriteRunRecord(temp, context.command_line, record);
    });
    outputs.Commit();
    std::printf("wrote %s (%zu triangles)\n", exp->out.string().c_str(), s.triangles.size());
  }));
}

}  // namespace codedvo::apps
