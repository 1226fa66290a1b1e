// codedvo example: writes the built-in synthetic RGB-D frame (textured planes at three depths)
// as a one-frame sequence folder, so every later stage can run without external data.
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "apps/commands.h"
#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/run_record.h"
#include "core/srgb.h"
#include "core/synthetic_rgbd.h"

namespace codedvo::apps {
namespace {

struct ExampleFlags {
  std::filesystem::path out_dir;
  SyntheticRgbdOptions frame;
};

Image EncodeSrgb(const Image& linear) {
  Image encoded = linear;
  for (float& v : encoded.pixels)
    v = LinearToSrgb(std::clamp(v, 0.0f, 1.0f));
  return encoded;
}

void RunExample(const ExampleFlags& flags, const CommandContext& context) {
  const RgbdFrame frame = MakeSyntheticRgbd(flags.frame);
  const std::filesystem::path& dir = flags.out_dir;
  const std::string stem = "000000";
  WriteImage(dir / "rgb" / (stem + ".png"), EncodeSrgb(frame.rgb_linear));
  WriteImage(dir / "linear" / (stem + ".exr"), frame.rgb_linear);
  WriteDepth(dir / "depth" / (stem + ".exr"), frame.depth_m, 1.0);
  WriteDepth(dir / "depth" / (stem + ".png"), frame.depth_m, 5000.0);
  WriteTextFileAtomically(dir / "rgb.txt", "# timestamp filename\n0.000000 rgb/" + stem + ".png\n");
  WriteTextFileAtomically(dir / "depth.txt",
                          "# timestamp filename\n0.000000 depth/" + stem + ".png\n");
  RunRecord record;
  record.info["stage"] = "example";
  record.info["options"] = {{"width", flags.frame.width},
                            {"height", flags.frame.height},
                            {"seed", flags.frame.seed},
                            {"far_depth_m", flags.frame.far_depth_m},
                            {"mid_depth_m", flags.frame.mid_depth_m},
                            {"near_depth_m", flags.frame.near_depth_m},
                            {"slanted_floor", flags.frame.slanted_floor}};
  record.stats["frames"] = 1;
  WriteRunRecord(dir / "example.json", context.command_line, record);
  std::printf("wrote %s (rgb/, linear/, depth/, rgb.txt, depth.txt, example.json)\n",
              dir.string().c_str());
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
