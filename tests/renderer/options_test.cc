// The renderer's options are bound once (their Table()): JSON round trips and strict reading,
// one `codedvo render` flag per field with the table's help and default, and the run record
// and camera.json written from the same tables.
#include <gtest/gtest.h>

#include "core/json_fields.h"
#include "renderer/camera.h"
#include "renderer/handheld_trajectory.h"
#include "renderer/path_tracer.h"
#include "renderer/sequence_writer.h"
#include "tests/core/test_dir.h"
#include "tests/option_table_test_util.h"
#include "tests/test_util.h"

namespace codedvo::renderer {
namespace {

namespace fs = std::filesystem;

TEST(RendererOptions, TablesRoundTripTheirJsonAndNameUnknownKeys) {
  RenderOptions render;
  render.spp = 4;
  render.environment = {0.5f, 0.25f, 1.0f};
  render.layer_depths_m = {0.5, 1.0, 2.0};
  render.diffuse_only = true;
  render.denoise = true;
  render.denoiser.iterations = 3;
  testing::ExpectJsonRoundTrip(RenderOptions::Table(), render);
  // The JSON of run records and camera.json: the table's, plus what the channels mean; threads
  // is left out (the output does not depend on it).
  nlohmann::json expected = RenderOptions::Table().ToJson(render);
  expected["wavelengths_nm"] = {610, 530, 470};
  EXPECT_EQ(render.ToJson(), expected);
  EXPECT_FALSE(render.ToJson().contains("threads"));
  HandheldOptions handheld;
  handheld.seed = 7;
  handheld.pitch_min_deg = -30;
  testing::ExpectJsonRoundTrip(HandheldOptions::Table(), handheld);
  SequenceOptions sequence;
  sequence.exposure = 2.0;
  testing::ExpectJsonRoundTrip(SequenceOptions::Table(), sequence);
  PinholeCamera camera;
  camera.guard_px = 12;
  testing::ExpectJsonRoundTrip(PinholeCamera::Table(), camera);
  // The camera's keys are camera.json's intrinsics.
  EXPECT_EQ(PinholeCamera::Table().ToJson(camera), camera.Intrinsics().ToJson());
}

TEST(RenderCli, EveryOptionFieldHasOneFlagWithItsHelpAndDefault) {
  const testing::CliResult r = testing::RunCli("render --help");
  ASSERT_EQ(r.status, 0) << r.output;
  // --frames (also TUM's) sets the handheld frames; --environment is one radiance for R, G, B
  // with a default that depends on the scene; the layer depths come from the depth samples.
  testing::ExpectOneFlagPerField(r.output, HandheldOptions::Table(), {"frames"});
  testing::ExpectOneFlagPerField(r.output, RenderOptions::Table(),
                                 {"environment", "layer_depths_m"});
  testing::ExpectOneFlagPerField(r.output, PinholeCamera::Table());
  testing::ExpectOneFlagPerField(r.output, SequenceOptions::Table());
  for (const char* flag : {"--frames", "--environment", "--threads", "--depths-m", "--shard",
                           "--out", "--guard", "--trajectory-seed"})
    EXPECT_EQ(testing::FlagEntries(r.output, flag).size(), 1u) << flag;
}

// The flags reach the options, and the run record and camera.json hold them as the tables
// write them.
TEST(RenderCli, RecordAndCameraJsonHoldTheTablesJson) {
  testing::TempDir dir;
  const fs::path seq = dir / "seq";
  const testing::CliResult r = testing::RunCli(
      "render --scene builtin:corridor --trajectory builtin:handheld --frames 1 --spp 2 "
      "--width 8 --height 6 --fx 6 --fy 6 --cx 3.5 --cy 2.5 --guard 2 --roulette-bounce 2 "
      "--tile-px 4 --trajectory-seed 3 --pitch-max-deg -5 --exposure 0.5 --quiet --out " +
      seq.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json options = ReadJsonFile((seq / "render.json").string())["info"]["options"];
  EXPECT_EQ(options["render"]["spp"], 2);
  EXPECT_EQ(options["render"]["roulette_bounce"], 2);
  EXPECT_EQ(options["render"]["tile_px"], 4);
  EXPECT_EQ(options["render"]["layer_depths_m"].size(), 27u);
  EXPECT_EQ(options["camera"]["guard_px"], 2);
  EXPECT_EQ(options["exposure"], 0.5);
  EXPECT_EQ(options["resume"], false);
  EXPECT_EQ(options["shard"], "0/1");
  const nlohmann::json source = ReadJsonFile((seq / "camera.json").string())["source"];
  EXPECT_EQ(source["render"], options["render"]);
  const nlohmann::json trajectory = source["trajectory_options"];
  EXPECT_EQ(trajectory.size(), HandheldOptions::Table().fields().size());
  EXPECT_EQ(trajectory["seed"], 3);
  EXPECT_EQ(trajectory["pitch_max_deg"], -5.0);
  EXPECT_EQ(trajectory["frames"], 1);
  // A bad value of a table-bound flag names the flag, then the field.
  const testing::CliResult bad = testing::RunCli(
      "render --scene builtin:corridor --trajectory builtin:handheld --frames 1 --spp 1 "
      "--width 8 --height 6 --tile-px 0 --quiet --out " +
      (dir / "bad").string());
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("--tile-px: render: tile_px must be in [1, 1024]"), std::string::npos)
      << bad.output;
}

// The memory a frame needs is estimated before anything is rendered or written; the camera
// refuses frames above kMaxImagePixels (16000 x 16000 used to fail with std::bad_alloc after
// minutes, leaving camera.json behind).
TEST(RenderLimits, FrameMemoryIsEstimatedAndCheckedUpFront) {
  PinholeCamera camera;
  camera.width = 640;
  camera.height = 480;
  RenderOptions options;
  // Frame buffers and copies 48 bytes per pixel, guide buffers 28, the denoiser 100.
  EXPECT_EQ(EstimateFrameBytes(camera, options), 640u * 480u * 76u);
  options.denoise = true;
  EXPECT_EQ(EstimateFrameBytes(camera, options), 640u * 480u * 176u);
  options.denoise = false;
  options.layer_depths_m = {0.5, 1.0, 2.0};
  EXPECT_EQ(EstimateFrameBytes(camera, options), 640u * 480u * (76u + 4u + 3u * 24u * 2u));
  camera.width = 16000;
  camera.height = 8000;
  EXPECT_EQ(testing::ErrorOf([&] { CheckFrameMemory(camera, options, 1ull << 30); }),
            "render: a 16000x8000 frame with 3 layers needs about 26.7 GiB of memory, more than "
            "the 1.0 GiB this machine has");
  EXPECT_EQ(testing::ErrorOf([&] { CheckFrameMemory(camera, options, 1ull << 40); }), "");
  camera.height = 16000;
  EXPECT_EQ(testing::ErrorOf([&] { camera.Check(); }),
            "camera: width x height with the guard band is 16000x16000 = 256000000 pixels, above "
            "the limit of 134217728");
}

}  // namespace
}  // namespace codedvo::renderer
