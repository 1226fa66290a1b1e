// codedvo example: writes the built-in synthetic RGB-D frame (textured planes at three depths)
// as a one-frame sequence folder, so every later stage can run without external data.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/run_record.h"
#include "core/sequence_folder.h"
#include "core/synthetic_rgbd.h"

namespace codedvo::apps {
namespace {

struct ExampleFlags {
  std::filesystem::path out_dir;
  SyntheticRgbdOptions frame;
};

nlohmann::json FrameOptionsJson(const SyntheticRgbdOptions& o) {
  return {{"width", o.width},
          {"height", o.height},
          {"seed", o.seed},
          {"far_depth_m", o.far_depth_m},
          {"mid_depth_m", o.mid_depth_m},
          {"near_depth_m", o.near_depth_m},
          {"slanted_floor", o.slanted_floor}};
}

// The frame is drawn, not projected; the intrinsics are ICL-NUIM's scaled to its size, so that
// later stages (odometry, plots) have a camera to work with.
SequenceCamera ExampleCamera(const SyntheticRgbdOptions& o) {
  SequenceCamera camera;
  camera.intrinsics = {o.width,
                       o.height,
                       481.2 * o.width / 640.0,
                       480.0 * o.height / 480.0,
                       (o.width - 1) / 2.0,
                       (o.height - 1) / 2.0,
                       0};
  camera.frames = 1;
  camera.version = CodedvoVersion();
  camera.source = {{"generator", "codedvo example"}, {"frame", FrameOptionsJson(o)}};
  return camera;
}

void RunExample(const ExampleFlags& flags, const CommandContext& context) {
  const RgbdFrame frame = MakeSyntheticRgbd(flags.frame);
  const SequenceFolder folder{flags.out_dir};
  const std::string stem = FrameStem(0);
  ImageWriteOptions srgb;
  srgb.png_srgb = true;
  WriteImage(folder.Rgb(stem), frame.rgb_linear, srgb);
  WriteImage(folder.Linear(stem), frame.rgb_linear);
  WriteDepth(folder.DepthExr(stem), frame.depth_m, 1.0);
  WriteDepth(folder.DepthPng(stem), frame.depth_m, kSequencePngDepthScale);
  Trajectory poses;
  poses.poses.push_back(MakeStampedPose(0.0, Eigen::Isometry3d::Identity()));
  WriteSequenceIndex(folder.root, poses);
  WriteSequenceCamera(folder.CameraJson(), ExampleCamera(flags.frame));
  RunRecord record;
  record.stage = "example";
  record.options = FrameOptionsJson(flags.frame);
  record.outputs = {folder.root.string()};
  record.stats["frames"] = 1;
  WriteRunRecord(folder.root / "example.json", context.command_line, record);
  std::printf(
      "wrote %s (rgb/, linear/, depth/, camera.json, rgb.txt, depth.txt, associations.txt, "
      "groundtruth.txt, example.json)\n",
      folder.root.string().c_str());
}

}  // namespace

void AddExampleCommand(CLI::App& app, const CommandContext& context) {
  auto flags = std::make_shared<ExampleFlags>();
  CLI::App* command = app.add_subcommand(
      "example", "Write the built-in synthetic RGB-D frame (textured planes) as a sequence folder");
  command->add_option("--out", flags->out_dir, "Output sequence folder")->required();
  command->add_option("--width", flags->frame.width, "Image width in pixels")
      ->capture_default_str();
  command->add_option("--height", flags->frame.height, "Image height in pixels")
      ->capture_default_str();
  command->add_option("--seed", flags->frame.seed, "Texture seed")->capture_default_str();
  command->add_option("--far-depth-m", flags->frame.far_depth_m, "Back wall depth (m)")
      ->capture_default_str();
  command->add_option("--mid-depth-m", flags->frame.mid_depth_m, "Middle board depth (m)")
      ->capture_default_str();
  command->add_option("--near-depth-m", flags->frame.near_depth_m, "Near card depth (m)")
      ->capture_default_str();
  command->add_flag("--slanted-floor", flags->frame.slanted_floor,
                    "Add a floor ramp through every depth in between");
  command->callback([flags, &context] { RunExample(*flags, context); });
}

}  // namespace codedvo::apps
