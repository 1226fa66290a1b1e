// Handheld trajectories, sequence folders (layout, shards, resume, guard band) and bad input
// through `codedvo render`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

#include "core/atomic_file.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "renderer/handheld_trajectory.h"
#include "renderer/ray_caster.h"
#include "renderer/sequence_writer.h"
#include "scenes/builtin_scenes.h"
#include "tests/core/test_dir.h"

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
    if (i > 0) {
      const double step = (p - a.poses[i - 1].WorldFromCam().translation()).norm();
      EXPECT_LT(step, 0.03);  // 0.4 m/s at 30 fps is 1.3 cm per frame.
      EXPECT_GT(step, 0.005);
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
  // Layers: A.k, R.k, G.k, B.k and Z channels.
  ImageFileInfo info;
  const Image layers = ReadImage(dir / "layers/000000.exr", &info);
  EXPECT_EQ(layers.channels, 17);
  const Image alpha = SelectChannels(layers, info, {"A.0", "A.1", "A.2", "A.3"}, dir / "layers");
  for (size_t p = 0; p < alpha.PixelCount(); ++p)
    EXPECT_NEAR(alpha.pixels[4 * p] + alpha.pixels[4 * p + 1] + alpha.pixels[4 * p + 2] +
                    alpha.pixels[4 * p + 3],
                1.0, 1e-6);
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
  // Frame 1 re-rendered by another shard layout has the same pixels: shards merge by construction.
  EXPECT_EQ(ReadImage(dir / "linear/000001.exr").pixels, frame1);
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
  ImageFileInfo info;
  const Image layers = ReadImage(dir / "layers/000000.exr", &info);
  const Image z = SelectChannels(layers, info, {"Z"}, dir / "layers");
  const Image depth = ReadDepth(dir / "depth/000000.exr", 1.0);
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 16; ++x)
      EXPECT_EQ(depth.At(x, y), z.At(x + 3, y + 3));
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
  EXPECT_TRUE(fs::exists(dir / "ok" / "render.json"));
  EXPECT_TRUE(fs::exists(dir / "ok" / "rgb" / "000000.png"));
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
