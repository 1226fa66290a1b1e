// Handheld trajectories, sequence folders (layout, shards, resume, guard band) and bad input
// through `codedvo render`.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "core/atomic_file.h"
#include "core/deep_layers.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/sequence_folder.h"
#include "renderer/depth_statistics.h"
#include "renderer/handheld_trajectory.h"
#include "renderer/ray_caster.h"
#include "renderer/sequence_writer.h"
#include "renderer/trajectory_source.h"
#include "scenes/builtin_scenes.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo::renderer {
namespace {

namespace fs = std::filesystem;

TEST(HandheldTrajectory, SmoothCollisionFreeUprightAndSeeded) {
  const scenes::Scene s = scenes::MakeBuiltinScene("livingroom", 1);
  const RayCaster caster(s);
  HandheldOptions o;
  o.frames = 90;
  const Trajectory a = MakeHandheldTrajectory(s, caster, o);
  const Trajectory b = MakeHandheldTrajectory(s, caster, o);
  o.seed = 2;
  const Trajectory c = MakeHandheldTrajectory(s, caster, o);
  ASSERT_EQ(a.size(), 90u);
  EXPECT_EQ(FormatTumTrajectory(a), FormatTumTrajectory(b));
  EXPECT_NE(FormatTumTrajectory(a), FormatTumTrajectory(c));
  for (size_t i = 0; i < a.size(); ++i) {
    const Eigen::Isometry3d pose = a.poses[i].WorldFromCam();
    EXPECT_NEAR(a.poses[i].timestamp_s, i / 30.0, 1e-12);
    EXPECT_GT(pose.linear().col(1).dot(Eigen::Vector3d(0, -1, 0)), 0.9);  // Camera y ~ down.
    const Eigen::Vector3d p = pose.translation();
    EXPECT_LT(std::fabs(pose.linear().col(0).y()), std::sin(5 * M_PI / 180));  // Small roll.
    if (i > 0) {
      const Eigen::Isometry3d prev = a.poses[i - 1].WorldFromCam();
      const double step = (p - prev.translation()).norm();
      EXPECT_LT(step, 0.03);  // 0.4 m/s at 30 fps is 1.3 cm per frame.
      EXPECT_GT(step, 0.005);
      // Turns toward look-at targets are smooth: below 90 deg/s, 3 deg per frame.
      EXPECT_LT(Eigen::AngleAxisd(prev.linear().transpose() * pose.linear()).angle(),
                3 * M_PI / 180);
    }
    // Clearance: no surface within 0.2 m in any of 26 directions.
    for (int x = -1; x <= 1; ++x)
      for (int y = -1; y <= 1; ++y)
        for (int z = -1; z <= 1; ++z) {
          if (!x && !y && !z) continue;
          const Eigen::Vector3d d = Eigen::Vector3d(x, y, z).normalized();
          EXPECT_FALSE(caster.Occluded({float(p.x()), float(p.y()), float(p.z())},
                                       {float(d.x()), float(d.y()), float(d.z())}, 0.0f, 0.2f));
        }
  }
}

Trajectory Line(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.linear() = Eigen::AngleAxisd(3.14159265, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(0, 1.5, -5.0 + 0.05 * i);
    t.poses.push_back(MakeStampedPose(i / 30.0, pose));
  }
  return t;
}

struct Fixture {
  scenes::Scene scene = scenes::MakeBuiltinScene("corridor", 1);
  RenderOptions render;
  PinholeCamera camera;
  Fixture() {
    render.spp = 2;
    render.max_bounces = 2;
    render.layer_depths_m = {0.5, 1.0, 2.0, 4.0};
    camera.width = 16;
    camera.height = 12;
    camera.fx = camera.fy = 12.0;
    camera.cx = 7.5;
    camera.cy = 5.5;
  }
};

// The trajectory source: a TUM file's first N poses, or builtin:handheld; errors name the file
// or the field, never a flag.
TEST(TrajectorySource, TumPrefixHandheldAndErrors) {
  testing::TempDir dir;
  const scenes::Scene scene = scenes::MakeBuiltinScene("corridor", 1);
  const RayCaster caster(scene);
  WriteTumTrajectory(dir / "t.txt", Line(5));
  EXPECT_EQ(LoadTrajectory({(dir / "t.txt").string(), 3, {}}, scene, caster).size(), 3u);
  EXPECT_EQ(LoadTrajectory({(dir / "t.txt").string(), 0, {}}, scene, caster).size(), 5u);
  const std::string few = testing::ErrorOf([&] {
    LoadTrajectory({(dir / "t.txt").string(), 9, {}}, scene, caster);
  });
  EXPECT_NE(few.find("t.txt: has 5 poses, fewer than the 9 frames"), std::string::npos) << few;
  EXPECT_EQ(LoadTrajectory({"builtin:handheld", 4, {}}, scene, caster).size(), 4u);
  for (const TrajectorySource& bad :
       {TrajectorySource{"builtin:handheld", 0, {}}, TrajectorySource{"builtin:spiral", 3, {}},
        TrajectorySource{"", 3, {}}}) {
    const std::string m = testing::ErrorOf([&] { bad.Check(); });
    EXPECT_NE(m.find("trajectory source:"), std::string::npos) << m;
    EXPECT_EQ(m.find("--"), std::string::npos) << m;
  }
}

TEST(Sequence, WritesTheFolderLayoutAndIndexFiles) {
  testing::TempDir dir;
  Fixture f;
  const PathTracer tracer(f.scene, f.render);
  SequenceOptions o;
  o.out_dir = dir.path();
  const Trajectory poses = Line(3);
  const SequenceStats st =
      RenderSequence(tracer, f.camera, poses, o, {{"scene", "builtin:corridor"}});
  EXPECT_EQ(st.rendered, 3);
  for (const char* p : {"rgb/000002.png", "linear/000002.exr", "depth/000002.exr",
                        "depth/000002.png", "layers/000002.exr", "camera.json", "rgb.txt",
                        "depth.txt", "associations.txt", "groundtruth.txt"})
    EXPECT_TRUE(fs::exists(dir / p)) << p;
  // groundtruth.txt reads back bit for bit.
  const Trajectory back = ReadTumTrajectory(dir / "groundtruth.txt");
  EXPECT_EQ(FormatTumTrajectory(back), FormatTumTrajectory(poses));
  EXPECT_NE(ReadTextFile(dir / "associations.txt")
                .find("0.033333 rgb/000001.png 0.033333 depth/000001.png"),
            std::string::npos);
  // Depth PNG is metres x 5000 (saturating at 65535 / 5000 = 13.107 m); EXR and PNG agree.
  const Image d_exr = ReadDepth(dir / "depth/000000.exr", 1.0);
  const Image d_png = ReadDepth(dir / "depth/000000.png", 5000.0);
  int compared = 0;
  for (size_t i = 0; i < d_exr.pixels.size(); ++i) {
    if (d_exr.pixels[i] > 13.1f) {
      EXPECT_NEAR(d_png.pixels[i], 13.107f, 1e-4);
      continue;
    }
    EXPECT_NEAR(d_exr.pixels[i], d_png.pixels[i], 1.1e-4);
    ++compared;
  }
  EXPECT_GT(compared, 50);
  // Layers: a deep file with the bank's depths, at least one sample per pixel, flattening to
  // linear/ (to half precision: R, G, B are HALF).
  const DeepLayers layers = ReadDeepLayers(dir / "layers/000000.exr");
  EXPECT_EQ(layers.layer_depths_m, f.render.layer_depths_m);
  EXPECT_EQ(layers.width, 16);
  EXPECT_GE(layers.SampleCount(), layers.PixelCount());
  const Image flat = FlattenDeepLayers(layers);
  const Image linear = ReadImage(dir / "linear/000000.exr");
  ASSERT_EQ(flat.pixels.size(), linear.pixels.size());
  for (size_t i = 0; i < flat.pixels.size(); ++i)
    EXPECT_NEAR(flat.pixels[i], linear.pixels[i], 1e-3 * linear.pixels[i] + 1e-6);
  // OpenImageIO's oiiotool reads it as a deep image (skipped where it is not installed).
  if (std::system("command -v oiiotool > /dev/null 2>&1") == 0) {
    const std::string cmd = "oiiotool --info -v " + (dir / "layers/000000.exr").string() + " > " +
                            (dir / "info.txt").string() + " 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const std::string info = ReadTextFile(dir / "info.txt");
    EXPECT_NE(info.find("12, 6 channel, deep"), std::string::npos) << info;
    EXPECT_NE(info.find("layer (uint)"), std::string::npos) << info;
  }
  const nlohmann::json cam = ReadJsonFile((dir / "camera.json").string());
  EXPECT_EQ(cam["intrinsics"]["fx"], 12.0);
  EXPECT_EQ(cam["source"]["scene"], "builtin:corridor");
  EXPECT_EQ(cam["frames"], 3);
  EXPECT_EQ(cam["layer_depths_m"].size(), 4u);
  // A second, different run into the same folder is refused.
  f.render.spp = 4;
  const PathTracer other(f.scene, f.render);
  EXPECT_THROW(RenderSequence(other, f.camera, poses, o, {{"scene", "builtin:corridor"}}), Error);
}

TEST(Sequence, ShardsPartitionFramesAndResumeSkipsCompleteOnes) {
  testing::TempDir dir;
  Fixture f;
  const PathTracer tracer(f.scene, f.render);
  SequenceOptions o;
  o.out_dir = dir.path();
  o.shard_index = 1;
  o.shard_count = 2;
  const Trajectory poses = Line(5);
  SequenceStats st = RenderSequence(tracer, f.camera, poses, o, {});
  EXPECT_EQ(st.rendered, 2);  // Frames 1 and 3.
  EXPECT_TRUE(fs::exists(dir / "rgb/000003.png"));
  EXPECT_FALSE(fs::exists(dir / "rgb/000002.png"));
  const std::vector<float> frame1 = ReadImage(dir / "linear/000001.exr").pixels;
  o.shard_index = 0;
  st = RenderSequence(tracer, f.camera, poses, o, {});
  EXPECT_EQ(st.rendered, 3);
  // Resume: everything complete, then one frame's last file removed.
  o.shard_count = 1;
  o.resume = true;
  st = RenderSequence(tracer, f.camera, poses, o, {});
  EXPECT_EQ(st.rendered, 0);
  EXPECT_EQ(st.skipped, 5);
  fs::remove(dir / "rgb/000001.png");
  st = RenderSequence(tracer, f.camera, poses, o, {});
  EXPECT_EQ(st.rendered, 1);
  EXPECT_EQ(st.redone, 0);
  // A file truncated or emptied after its write makes its frame broken: rendered again. A
  // temporary of a dead process goes; the folder's files are whole again.
  fs::resize_file(dir / "linear/000002.exr", 100);
  fs::resize_file(dir / "layers/000004.exr", 0);
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  const fs::path stale = dir / ("layers/.000003.tmp-" + std::to_string(dead) + "-7-9.exr");
  WriteTextFileAtomically(stale, "half");
  st = RenderSequence(tracer, f.camera, poses, o, {});
  EXPECT_EQ(st.rendered, 2);
  EXPECT_EQ(st.redone, 2);
  EXPECT_EQ(st.skipped, 3);
  EXPECT_EQ(st.temporaries_removed, 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(ReadDeepLayers(dir / "layers/000004.exr").width, f.camera.RenderWidth());
  // Frame 1 re-rendered by another shard layout has the same pixels: shards merge by construction.
  EXPECT_EQ(ReadImage(dir / "linear/000001.exr").pixels, frame1);
}

// --denoise: linear/ holds the denoised radiance and layers/ flattens to it; --aovs writes the
// guides (albedo/, normal/, guard-padded); camera.json records both and the denoiser's options;
// --resume checks the guide files too.
TEST(Sequence, DenoisedFramesAndGuideBuffers) {
  testing::TempDir dir;
  Fixture f;
  f.camera.guard_px = 2;
  f.render.denoise = true;
  const PathTracer tracer(f.scene, f.render);
  SequenceOptions o;
  o.out_dir = dir.path();
  o.aovs = true;
  RenderSequence(tracer, f.camera, Line(2), o, {});
  const Image linear = ReadImage(dir / "linear/000001.exr");
  const Image flat = FlattenDeepLayers(ReadDeepLayers(dir / "layers/000001.exr"));
  ASSERT_EQ(flat.pixels.size(), linear.pixels.size());
  for (size_t i = 0; i < flat.pixels.size(); ++i)
    EXPECT_NEAR(flat.pixels[i], linear.pixels[i], 2e-3 * linear.pixels[i] + 1e-6);
  // The same frame without the denoiser differs (the corridor at 2 spp is noisy).
  RenderOptions plain = f.render;
  plain.denoise = false;
  const Image noisy =
      PathTracer(f.scene, plain).Render(f.camera, Line(2).poses[1].WorldFromCam(), 1).linear;
  double change = 0;
  for (size_t i = 0; i < noisy.pixels.size(); ++i)
    change += std::fabs(noisy.pixels[i] - linear.pixels[i]);
  EXPECT_GT(change / noisy.pixels.size(), 1e-3);
  const Image albedo = ReadImage(dir / "albedo/000001.exr");
  const Image normal = ReadImage(dir / "normal/000001.exr");
  EXPECT_EQ(albedo.width, 20);
  EXPECT_EQ(normal.height, 16);
  for (size_t p = 0; p < normal.PixelCount(); ++p) {
    const float* n = &normal.pixels[3 * p];
    EXPECT_LE(n[0] * n[0] + n[1] * n[1] + n[2] * n[2], 1.01f);  // Means of unit normals.
    for (int c = 0; c < 3; ++c)
      EXPECT_TRUE(albedo.pixels[3 * p + c] >= 0.0f && albedo.pixels[3 * p + c] <= 1.0f);
  }
  const nlohmann::json cam = ReadJsonFile((dir / "camera.json").string());
  EXPECT_EQ(cam["aovs"], true);
  EXPECT_EQ(cam["padded_folders"], (nlohmann::json{"linear", "layers", "albedo", "normal"}));
  EXPECT_EQ(cam["source"]["render"]["denoise"], true);
  EXPECT_EQ(cam["source"]["render"]["denoiser"]["iterations"], 5);
  EXPECT_EQ(ReadSequenceCamera(dir / "camera.json").aovs, true);
  // Resume: a damaged guide file makes its frame broken.
  o.resume = true;
  fs::resize_file(dir / "normal/000000.exr", 10);
  const SequenceStats st = RenderSequence(tracer, f.camera, Line(2), o, {});
  EXPECT_EQ(st.redone, 1);
  EXPECT_EQ(st.skipped, 1);
}

TEST(Sequence, GuardBandPadsLinearAndLayersAndCropsRgbAndDepth) {
  testing::TempDir dir;
  Fixture f;
  f.camera.guard_px = 3;
  const PathTracer tracer(f.scene, f.render);
  SequenceOptions o;
  o.out_dir = dir.path();
  RenderSequence(tracer, f.camera, Line(1), o, {});
  const Image linear = ReadImage(dir / "linear/000000.exr");
  EXPECT_EQ(linear.width, 22);
  EXPECT_EQ(linear.height, 18);
  const Image rgb = ReadImage(dir / "rgb/000000.png");
  EXPECT_EQ(rgb.width, 16);
  EXPECT_EQ(rgb.height, 12);
  const DeepLayers layers = ReadDeepLayers(dir / "layers/000000.exr");
  EXPECT_EQ(layers.width, 22);
  EXPECT_EQ(layers.height, 18);
  EXPECT_EQ(layers.guard_px, 3);
  const Image depth = ReadDepth(dir / "depth/000000.exr", 1.0);
  EXPECT_EQ(depth.width, 16);
  EXPECT_EQ(depth.height, 12);
}

// SequenceStats::depth holds the depth of the frames rendered, as depth/ stores it (W x H, the
// guard band left out), with the tracer's layer depths unless statistics_depths_m names others.
TEST(Sequence, DepthStatisticsOfTheRenderedFramesWithoutTheGuardBand) {
  testing::TempDir dir;
  Fixture f;
  f.camera.guard_px = 3;
  const PathTracer tracer(f.scene, f.render);
  SequenceOptions o;
  o.out_dir = dir / "a";
  const SequenceStats st = RenderSequence(tracer, f.camera, Line(2), o, {});
  ASSERT_EQ(st.depth.frames(), 2);
  EXPECT_EQ(st.depth.pixels(), 2u * 16 * 12);
  EXPECT_EQ(st.depth.layer_depths_m(), f.render.layer_depths_m);
  DepthStatistics from_files(f.render.layer_depths_m);
  for (const char* name : {"depth/000000.exr", "depth/000001.exr"})
    from_files.AddFrame(ReadDepth(dir / "a" / name, 1.0));
  EXPECT_EQ(st.depth.ToJson(), from_files.ToJson());
  EXPECT_GT(st.depth.per_frame()[1].median_m, 1.0);
  o.out_dir = dir / "b";
  o.statistics_depths_m = {1.0, 10.0};
  EXPECT_EQ(RenderSequence(tracer, f.camera, Line(2), o, {}).depth.LayerOccupancy().size(), 2u);
}

int RunCli(const std::string& args, const fs::path& log) {
  const std::string cmd = std::string(CODEDVO_CLI) + " " + args + " > " + log.string() + " 2>&1";
  return std::system(cmd.c_str());
}

TEST(RenderCli, BadTrajectoryAndBadSceneGiveClearErrorsAndNoOutput) {
  testing::TempDir dir;
  {
    std::ofstream bad(dir / "bad.txt");
    bad << "0 0 0 0 0 0 0 1\n0.1 1 2 3\n";
  }
  const std::string common =
      " --frames 1 --spp 1 --width 8 --height 6 --fx 6 --fy 6 --cx 3.5 --cy 2.5 --quiet";
  EXPECT_NE(RunCli("render --scene builtin:corridor --trajectory " + (dir / "bad.txt").string() +
                       common + " --out " + (dir / "seq").string(),
                   dir / "log1"),
            0);
  const std::string log1 = ReadTextFile(dir / "log1");
  EXPECT_NE(log1.find("bad.txt"), std::string::npos) << log1;
  EXPECT_FALSE(fs::exists(dir / "seq" / "rgb"));
  EXPECT_NE(
      RunCli("render --scene " + (dir / "missing.glb").string() + " --trajectory builtin:handheld" +
                 common + " --out " + (dir / "seq2").string(),
             dir / "log2"),
      0);
  EXPECT_NE(ReadTextFile(dir / "log2").find("missing.glb"), std::string::npos);
  EXPECT_NE(RunCli("render --scene builtin:corridor --trajectory builtin:spiral" + common +
                       " --out " + (dir / "seq3").string(),
                   dir / "log3"),
            0);
  EXPECT_NE(ReadTextFile(dir / "log3").find("builtin:handheld"), std::string::npos);
  // A bad value of a flag the library checks names the flag, then the field.
  const std::string tiny = std::string(CODEDVO_TEST_DIR) + "/data/scenes/tiny.gltf";
  EXPECT_NE(RunCli("render --scene " + tiny + " --scale -1 --trajectory builtin:handheld" + common +
                       " --out " + (dir / "seq5").string(),
                   dir / "log6"),
            0);
  EXPECT_NE(ReadTextFile(dir / "log6")
                .find("--scale: glTF load options: scale must be positive and finite, got -1"),
            std::string::npos)
      << ReadTextFile(dir / "log6");
  EXPECT_NE(
      RunCli("render --scene builtin:corridor --trajectory builtin:handheld --frames 1 --spp 0 "
             "--width 8 --height 6 --quiet --out " +
                 (dir / "seq6").string(),
             dir / "log7"),
      0);
  EXPECT_NE(ReadTextFile(dir / "log7").find("--spp: render: spp must be in [1, 1048576]"),
            std::string::npos)
      << ReadTextFile(dir / "log7");
  EXPECT_FALSE(fs::exists(dir / "seq5" / "rgb"));
  // --shard is parsed by the CLI: i/N with 0 <= i < N.
  for (const char* shard : {"8/8", "1-2", "1/2x"}) {
    EXPECT_NE(RunCli("render --scene builtin:corridor --trajectory builtin:handheld" + common +
                         " --shard " + shard + " --out " + (dir / "seq4").string(),
                     dir / "log5"),
              0);
    EXPECT_NE(ReadTextFile(dir / "log5").find(std::string("--shard '") + shard + "'"),
              std::string::npos)
        << ReadTextFile(dir / "log5");
  }
  // And a good run writes the run record.
  EXPECT_EQ(RunCli("render --scene builtin:corridor --trajectory builtin:handheld" + common +
                       " --out " + (dir / "ok").string(),
                   dir / "log4"),
            0)
      << ReadTextFile(dir / "log4");
  EXPECT_TRUE(fs::exists(dir / "ok" / "rgb" / "000000.png"));
  // The run record holds the depth statistics over the default bank's 27 layers.
  const nlohmann::json depth =
      ReadJsonFile((dir / "ok" / "render.json").string())["stats"]["depth"];
  EXPECT_EQ(depth["frames"], 1);
  EXPECT_EQ(depth["pixels"], 48);
  EXPECT_EQ(depth["layer_depths_m"].size(), 27u);
  double occupancy = 0;
  for (double a : depth["layer_occupancy"])
    occupancy += a;
  EXPECT_NEAR(occupancy, 1.0, 1e-12);
  EXPECT_GT(depth["depth_m"]["p50"].get<double>(), 0.3);
}

}  // namespace
}  // namespace codedvo::renderer

namespace codedvo::renderer {
namespace {

// The shared real exports render sensibly from a generated handheld pose: mostly valid depth
// inside the room's extent and a lit, finite image.
TEST(SharedScenes, CornellBoxAndGodotLivingRoomRenderSensibly) {
  const fs::path shared = fs::path(CODEDVO_SHARED_DIR) / "scenes";
  struct Case {
    fs::path file;
    float environment;
    float max_depth_m;
  };
  for (const Case& c : {Case{shared / "cornell-box/cornellBox-2.80-Eevee-gltf.gltf", 0.0f, 6.0f},
                        Case{shared / "godot-living-room/living_room.glb", 1.0f, 60.0f}}) {
    const scenes::Scene s = scenes::LoadSceneSource(c.file.string(), {});
    RenderOptions o;
    o.spp = 4;
    o.max_bounces = 3;
    o.environment = {c.environment, c.environment, c.environment};
    const PathTracer tracer(s, o);
    HandheldOptions h;
    h.frames = 1;
    const Trajectory t = MakeHandheldTrajectory(s, tracer.caster(), h);
    PinholeCamera cam;
    cam.width = 32;
    cam.height = 24;
    cam.fx = cam.fy = 24.0;
    cam.cx = 15.5;
    cam.cy = 11.5;
    const RenderedFrame f = tracer.Render(cam, t.poses[0].WorldFromCam(), 0);
    int valid = 0;
    for (float d : f.depth_m.pixels) {
      EXPECT_LT(d, c.max_depth_m) << c.file;
      valid += d > 0.0f;
    }
    EXPECT_GT(valid, static_cast<int>(0.5 * f.depth_m.pixels.size())) << c.file;
    double mean = 0;
    for (float v : f.linear.pixels) {
      ASSERT_TRUE(std::isfinite(v));
      mean += v;
    }
    mean /= f.linear.pixels.size();
    EXPECT_GT(mean, 0.005) << c.file;
    EXPECT_LT(mean, 10.0) << c.file;
  }
}

}  // namespace
}  // namespace codedvo::renderer
