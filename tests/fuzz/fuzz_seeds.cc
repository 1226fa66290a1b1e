// Writes the seed corpora of the fuzz targets into <dir>/<target>/, each a small valid input made
// by the project's own writers or taken from the test fixtures (tests/data), so nothing large is
// committed. Usage: fuzz_seeds DIR
#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "core/atomic_file.h"
#include "core/image_io.h"
#include "core/npy.h"
#include "core/sequence_folder.h"
#include "core/trajectory.h"
#include "optics/coded_frame.h"
#include "optics/optics_options.h"
#include "optics/psf_bank_io.h"
#include "scenes/gltf_loader.h"
#include "scenes/gltf_writer.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;

Trajectory SmallTrajectory(double t0, double step) {
  Trajectory t;
  for (int i = 0; i < 5; ++i) {
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    pose.translate(Eigen::Vector3d(0.1 * i, 0.0, -0.05 * i));
    pose.rotate(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitY()));
    t.poses.push_back(MakeStampedPose(t0 + step * i, pose));
  }
  return t;
}

void TrajectorySeeds(const fs::path& dir) {
  const std::string ref = FormatTumTrajectory(SmallTrajectory(1.0, 0.1));
  WriteTextFileAtomically(dir / "trajectory/ref_only.txt", ref);
  const std::string pair = ref + '\0' + FormatTumTrajectory(SmallTrajectory(1.005, 0.1));
  WriteTextFileAtomically(dir / "trajectory/ref_est.txt", pair);
  WriteTextFileAtomically(dir / "trajectory/nanoseconds.txt",
                          "1403636579763555584,1,2,3,0,0,0,1\n1403636579813555456,1,2,3,0,0,0,1\n");
  const fs::path sequence = dir / "sequence";
  WriteSequenceIndex(sequence, SmallTrajectory(0.0, 1.0 / 30));
  for (const char* name : {"rgb.txt", "depth.txt", "associations.txt"})
    fs::copy_file(sequence / name, dir / "tum_index" / name);
  WriteTextFileAtomically(dir / "tum_index/icl.txt",
                          "0 depth/0.png 0 rgb/0.png\n1 depth/1.png 1 rgb/1.png\n");
  fs::remove_all(sequence);
}

void JsonSeeds(const fs::path& dir) {
  WriteTextFileAtomically(dir / "options_json/optics.json",
                          optics::OpticsOptions().ToJson().dump(1));
  WriteTextFileAtomically(dir / "options_json/code.json",
                          optics::CodeFrameOptions().ToJson().dump(1));
  WriteTextFileAtomically(dir / "options_json/partial.json",
                          "{\"focus_distance_m\": 1.2, \"depth_count\": 33}");
  WriteTextFileAtomically(
      dir / "result_record/ate.json",
      "{\"info\": {\"label\": \"mine\", \"inputs\": {\"est\": \"est.txt\"}}, \"stats\": "
      "{\"ate_rmse\": 0.012, \"pairs\": 60, \"rpe\": {\"trans\": 0.5, \"rot\": [1, 2]}, "
      "\"name\": \"x\", \"delta1\": 0.93}}");
  SequenceCamera camera;
  camera.intrinsics = {16, 12, 20.0, 20.0, 7.5, 5.5, 2};
  camera.layer_depths_m = {0.5, 1.0, 6.0};
  camera.frames = 3;
  camera.fps = 30.0;
  camera.version = "0.1.0";
  camera.source = {{"generator", "fuzz_seeds"}};
  WriteTextFileAtomically(dir / "camera_json/camera.json", camera.ToJson().dump(1));
}

void FileSeeds(const fs::path& dir, const fs::path& test_dir) {
  WriteNpy(dir / "npy/bank.npy", {1, 3, 3, 3}, std::vector<float>(27, 0.125f));
  WriteNpy(dir / "npy/image.npy", {2, 3}, {0, 1, 2, 3, 4, 5});
  optics::PsfBank bank;
  bank.depths_m = {0.5, 2.0};
  bank.kernel_size = 3;
  bank.values.assign(2 * 3 * 3 * 3, 1.0f / 9);
  bank.parameters = {{"source", "fuzz_seeds"}};
  optics::WritePsfBankExr(dir / "psf_bank/bank.exr", bank);
  std::string heights;
  std::string aperture;
  for (int r = 0; r < 5; ++r) {
    for (int c = 0; c < 5; ++c) {
      heights += std::to_string((r * 5 + c) * 1e-8) + (c < 4 ? " " : "\n");
      aperture += std::string((r - 2) * (r - 2) + (c - 2) * (c - 2) <= 4 ? "1" : "0") +
                  (c < 4 ? "\t" : "\n");
    }
  }
  WriteTextFileAtomically(dir / "height_map/heights.txt", "# 5 x 5 mask, metres\n" + heights);
  WriteTextFileAtomically(dir / "height_map/aperture.txt", aperture);
  // Float EXRs as the renderer writes them (ZIP): a depth map of two chunks, and colour.
  Image depth(6, 20, 1), colour(5, 3, 3);
  for (size_t i = 0; i < depth.pixels.size(); ++i)
    depth.pixels[i] = 0.5f + 0.25f * static_cast<float>(i % 9);
  for (size_t i = 0; i < colour.pixels.size(); ++i)
    colour.pixels[i] = 0.1f * static_cast<float>(i);
  ImageWriteOptions z;
  z.channel_names = {"Z"};
  WriteImage(dir / "float_exr/depth.exr", depth, z);
  WriteImage(dir / "float_exr/colour.exr", colour);
  const fs::path tiny = test_dir / "data/scenes/tiny.gltf";
  fs::copy_file(tiny, dir / "gltf/tiny.gltf");
  scenes::WriteGlb(scenes::LoadGltfScene(tiny), dir / "gltf/tiny.glb");
}

}  // namespace
}  // namespace codedvo

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::remove_all(dir);
  for (const char* target : {"npy", "trajectory", "tum_index", "options_json", "result_record",
                             "camera_json", "gltf", "psf_bank", "height_map", "float_exr"})
    std::filesystem::create_directories(dir / target);
  try {
    codedvo::TrajectorySeeds(dir);
    codedvo::JsonSeeds(dir);
    codedvo::FileSeeds(dir, CODEDVO_TEST_DIR);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_seeds: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
