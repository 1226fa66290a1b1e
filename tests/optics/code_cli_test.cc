// `codedvo code` end to end: single mode against the library, batch mode on small generated
// folders of every layout (CodedVO/NYU, EXR depth, sequence folder with layers/, ICL-NUIM and
// TUM associations), resume, thread-independent noise, and bad input (error names the file,
// non-zero exit, no output written).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "core/depth_io.h"
#include "core/image_io.h"
#include "core/json_fields.h"
#include "core/npy.h"
#include "core/srgb.h"
#include "optics/coded_frame.h"
#include "optics/optics_options.h"
#include "optics/psf_bank_io.h"
#include "tests/core/test_dir.h"
#include "tests/optics/coded_test_util.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

using testing::CliResult;
using testing::RunCli;

namespace fs = std::filesystem;
constexpr int kW = 24, kH = 20, kLayers = 27, kKernel = 5;

// A 27-layer bank of 5x5 asymmetric kernels (the default optics depths linspace(0.5, 6, 27)).
fs::path WriteBank(const fs::path& dir) {
  const optics::PsfBank bank = [] {
    optics::PsfBank b = testing::AsymmetricBank(kLayers, kKernel);
    b.depths_m = optics::OpticsOptions().DepthsM();
    return b;
  }();
  const fs::path path = dir / "bank.npy";
  WriteNpy(path, {static_cast<size_t>(kLayers), kKernel, kKernel, 3}, bank.values);
  return path;
}

// Depth ramp from 0.4 m (left) to 8 m (right): every layer and both out-of-range ends.
Image DepthRamp() {
  Image depth(kW, kH, 1);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      depth.At(x, y) = static_cast<float>(0.4 + 7.6 * x / (kW - 1) + 0.01 * y);
  return depth;
}

nlohmann::json ReadRecord(const fs::path& path) {
  return ReadJsonFile(path.string());
}

void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

class CodeCli : public ::testing::Test {
 protected:
  void SetUp() override { bank_ = WriteBank(dir_.path()); }
  std::string Bank() const { return " --bank " + bank_.string() + " --quiet"; }
  testing::TempDir dir_;
  fs::path bank_;
};

TEST_F(CodeCli, SingleModeMatchesTheLibraryAndWritesARecord) {
  WriteImage(dir_ / "rgb.png", testing::Texture(kW, kH, 1));
  WriteDepth(dir_ / "depth.exr", DepthRamp(), 1);
  for (const char* model : {"linear", "layered"}) {
    const fs::path out = dir_ / (std::string(model) + ".png");
    const CliResult r = RunCli("code --rgb " + (dir_ / "rgb.png").string() + " --depth " +
                               (dir_ / "depth.exr").string() + " --out " + out.string() +
                               " --model " + model + Bank());
    ASSERT_EQ(r.status, 0) << r.output;
    optics::CodeFrameOptions options;
    options.simulation.model = optics::ParseCodingModel(model);
    const optics::PsfBank bank = optics::ReadPsfBank(bank_, optics::OpticsOptions().DepthsM());
    const optics::CodedImageSimulator sim(bank, kW, kH, options.simulation);
    optics::CodeFrame(sim, bank, {dir_ / "rgb.png", dir_ / "depth.exr", {}, "rgb"}, options,
                      dir_ / "lib.png", 1);
    EXPECT_EQ(ReadImage(out).pixels, ReadImage(dir_ / "lib.png").pixels) << model;
    const nlohmann::json record = ReadRecord(fs::path(out).replace_extension(".json"));
    EXPECT_EQ(record["info"]["options"]["model"], model);
    EXPECT_EQ(record["stats"]["layers"], kLayers);
    EXPECT_EQ(record["stats"]["width"], kW);
  }
  // --help lists the options with units and defaults.
  const CliResult help = RunCli("code --help");
  EXPECT_EQ(help.status, 0);
  for (const char* text : {"--model", "--border", "--depth-scale", "code values per metre",
                           "--invalid-depth", "--noise-sigma", "(e-)", "--dataset", "=linear"})
    EXPECT_NE(help.output.find(text), std::string::npos) << text;
}

// rgb/ + depth/ with the given depth writer; returns the dataset folder.
fs::path MakeRgbdFolder(const fs::path& root, const std::vector<std::string>& stems,
                        const std::string& depth_ext, double depth_scale) {
  for (size_t i = 0; i < stems.size(); ++i) {
    WriteImage(root / "rgb" / (stems[i] + ".png"), testing::Texture(kW, kH, 10 + i));
    WriteDepth(root / "depth" / (stems[i] + depth_ext), DepthRamp(), depth_scale);
  }
  return root;
}

// Codes one frame in single mode for comparison.
Image CodeSingle(const std::string& bank_args, const fs::path& rgb, const fs::path& depth,
                 const fs::path& out, const std::string& extra) {
  const CliResult r = RunCli("code --rgb " + rgb.string() + " --depth " + depth.string() +
                             " --out " + out.string() + extra + bank_args);
  EXPECT_EQ(r.status, 0) << r.output;
  return ReadImage(out);
}

TEST_F(CodeCli, BatchCodedvoNyuLayoutUsesDepthScale1000AndResumes) {
  const fs::path data = MakeRgbdFolder(dir_ / "nyu", {"1", "2", "10"}, ".png", 1000);
  CliResult r = RunCli("code --dataset " + data.string() + " --threads 2" + Bank());
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path folder = data / "Codedphasecam-27Linear";
  EXPECT_EQ(testing::CountEntries(folder), 3);
  nlohmann::json record = ReadRecord(data / "Codedphasecam-27Linear.json");
  EXPECT_EQ(record["info"]["inputs"]["layout"], "codedvo-nyu");
  EXPECT_EQ(record["info"]["options"]["depth_scale"], 1000.0);
  EXPECT_EQ(record["stats"]["frames_coded"], 3);
  // Stage seconds, summed over frames: each stage took time, and together they fit in the
  // run's wall time on its 2 threads.
  const nlohmann::json& stats = record["stats"];
  for (const char* stage : {"read_seconds", "simulate_seconds", "write_seconds"})
    EXPECT_GT(stats[stage].get<double>(), 0.0) << stage;
  EXPECT_LE(stats["read_seconds"].get<double>() + stats["simulate_seconds"].get<double>() +
                stats["write_seconds"].get<double>(),
            2 * stats["seconds"].get<double>());
  const Image single = CodeSingle(Bank(), data / "rgb" / "10.png", data / "depth" / "10.png",
                                  dir_ / "single.png", " --depth-scale 1000");
  EXPECT_EQ(ReadImage(folder / "10.png").pixels, single.pixels);
  // Resume: nothing to do, then only the deleted frame.
  r = RunCli("code --dataset " + data.string() + Bank());
  ASSERT_EQ(r.status, 0) << r.output;
  record = ReadRecord(data / "Codedphasecam-27Linear.json");
  EXPECT_EQ(record["stats"]["frames_coded"], 0);
  EXPECT_EQ(record["stats"]["frames_skipped"], 3);
  EXPECT_EQ(record["stats"]["simulate_seconds"], 0.0);
  fs::remove(folder / "2.png");
  r = RunCli("code --dataset " + data.string() + Bank());
  ASSERT_EQ(r.status, 0) << r.output;
  record = ReadRecord(data / "Codedphasecam-27Linear.json");
  EXPECT_EQ(record["stats"]["frames_coded"], 1);
  EXPECT_TRUE(fs::exists(folder / "2.png"));
}

TEST_F(CodeCli, BatchExrDepthLayoutAndOutDir) {
  const fs::path data = MakeRgbdFolder(dir_ / "blender", {"000000", "000001"}, ".exr", 1);
  const CliResult r = RunCli("code --dataset " + data.string() + " --out-dir " +
                             (dir_ / "coded").string() + " --model layered --format exr" + Bank());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir_ / "coded" / "Codedphasecam-27Layered" / "000001.exr"));
  EXPECT_EQ(ReadRecord(dir_ / "coded" / "Codedphasecam-27Layered.json")["info"]["inputs"]["layout"],
            "exr-depth");
  EXPECT_FALSE(fs::exists(data / "Codedphasecam-27Layered"));
}

// A sequence folder with layers/: the layered model takes coverage and layer radiance from the
// stack (a uniform 0.125 radiance, which the layered model preserves exactly), scales it by
// camera.json's exposure (2) and crops the guard band (2 px), ignoring rgb/.
TEST_F(CodeCli, BatchSequenceFolderUsesLayerStacks) {
  const fs::path data = MakeRgbdFolder(dir_ / "seq", {"000000", "000001"}, ".exr", 1);
  const int g = 2;
  nlohmann::json camera = {{"intrinsics", {{"guard_px", g}}},
                           {"exposure", 2.0},
                           {"render", {{"layer_depths_m", optics::OpticsOptions().DepthsM()}}}};
  WriteText(data / "camera.json", camera.dump());
  // The renderer writes a TUM index too; camera.json must still win (guard band, layers/).
  WriteText(data / "associations.txt",
            "0 rgb/000000.png 0 depth/000000.png\n1 rgb/000001.png 1 depth/000001.png\n");
  ImageWriteOptions write;
  for (int k = 0; k < kLayers; ++k)
    for (const char* p : {"A", "R", "G", "B"})
      write.channel_names.push_back(std::string(p) + "." + std::to_string(k));
  Image stack(kW + 2 * g, kH + 2 * g, 4 * kLayers, 0.0f);
  for (int y = 0; y < stack.height; ++y) {
    for (int x = 0; x < stack.width; ++x) {
      const int near = x % 27, far = (x + 9) % 27;  // Two layers share each pixel.
      stack.At(x, y, 4 * near) += 0.4f;
      stack.At(x, y, 4 * far) += 0.6f;
      for (int k = 0; k < kLayers; ++k)
        for (int c = 1; c < 4; ++c)
          stack.At(x, y, 4 * k + c) = 0.125f;
    }
  }
  WriteImage(data / "layers" / "000000.exr", stack, write);
  WriteImage(data / "layers" / "000001.exr", stack, write);
  CliResult r = RunCli("code --dataset " + data.string() + " --model layered" + Bank());
  ASSERT_EQ(r.status, 0) << r.output;
  const Image coded = ReadImage(data / "Codedphasecam-27Layered" / "000001.png");
  ASSERT_EQ(coded.width, kW);
  ASSERT_EQ(coded.height, kH);
  const float expected = std::round(LinearToSrgb(0.25f) * 255) / 255;
  for (float v : coded.pixels)
    ASSERT_NEAR(v, expected, 1e-6);
  const nlohmann::json record = ReadRecord(data / "Codedphasecam-27Layered.json");
  EXPECT_EQ(record["info"]["inputs"]["layout"], "sequence");
  EXPECT_EQ(record["info"]["inputs"]["layer_stacks"], 2);
  // The linear model ignores layers/ and codes rgb/ + depth/.
  ASSERT_EQ(RunCli("code --dataset " + data.string() + Bank()).status, 0);
  EXPECT_NE(ReadImage(data / "Codedphasecam-27Linear" / "000001.png").pixels, coded.pixels);
  // Layers rendered for other depths than the bank's: an error naming camera.json.
  camera["render"]["layer_depths_m"] = {0.5, 1.0, 2.0};
  WriteText(data / "camera.json", camera.dump());
  r = RunCli("code --dataset " + data.string() + " --model layered --overwrite" + Bank());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("camera.json: layers/ were rendered for 3 depths"), std::string::npos)
      << r.output;
  // A guard band that does not match the stack's size: an error naming the stack.
  camera["render"]["layer_depths_m"] = optics::OpticsOptions().DepthsM();
  camera["intrinsics"]["guard_px"] = 1;
  WriteText(data / "camera.json", camera.dump());
  r = RunCli("code --dataset " + data.string() + " --model layered --overwrite" + Bank());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find(".exr: layer stack is 28x24 but the RGB image"), std::string::npos)
      << r.output;
}

// ICL-NUIM lists depth first, TUM's associate.py rgb first; depth PNGs are metres x 5000.
TEST_F(CodeCli, BatchTumAndIclAssociations) {
  for (bool depth_first : {true, false}) {
    const fs::path data = dir_ / (depth_first ? "icl" : "tum");
    MakeRgbdFolder(data, {"1305031102.175304", "1305031102.211214"}, ".png", 5000);
    std::string text = "# timestamp path timestamp path\n";
    for (const char* stem : {"1305031102.175304", "1305031102.211214"}) {
      const std::string rgb = std::string(stem) + " rgb/" + stem + ".png";
      const std::string depth = std::string(stem) + " depth/" + stem + ".png";
      text += depth_first ? depth + " " + rgb + "\n" : rgb + " " + depth + "\n";
    }
    WriteText(data / "associations.txt", text);
    const CliResult r = RunCli("code --dataset " + data.string() + Bank());
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json record = ReadRecord(data / "Codedphasecam-27Linear.json");
    EXPECT_EQ(record["info"]["inputs"]["layout"], "tum");
    EXPECT_EQ(record["stats"]["frames_coded"], 2);
    if (!depth_first) continue;  // One single-mode comparison is enough (CLI start-up is slow).
    const Image single = CodeSingle(Bank(), data / "rgb" / "1305031102.211214.png",
                                    data / "depth" / "1305031102.211214.png", dir_ / "single.png",
                                    " --depth-scale 5000");
    EXPECT_EQ(ReadImage(data / "Codedphasecam-27Linear" / "1305031102.211214.png").pixels,
              single.pixels);
  }
}

TEST_F(CodeCli, NoiseIsTheSameForAnyThreadCount) {
  const fs::path data = MakeRgbdFolder(dir_ / "nyu", {"1", "2", "3"}, ".png", 1000);
  const std::string noise = " --noise poisson-gaussian --full-well-electrons 2000 --seed 5";
  ASSERT_EQ(RunCli("code --dataset " + data.string() + " --threads 1 --out-dir " +
                   (dir_ / "a").string() + noise + Bank())
                .status,
            0);
  ASSERT_EQ(RunCli("code --dataset " + data.string() + " --threads 2 --out-dir " +
                   (dir_ / "b").string() + noise + Bank())
                .status,
            0);
  // Noise-free reference from the library.
  optics::CodeFrameOptions options;
  options.depth_scale = 1000;
  const optics::PsfBank bank = optics::ReadPsfBank(bank_, optics::OpticsOptions().DepthsM());
  const optics::CodedImageSimulator sim(bank, kW, kH, options.simulation);
  for (const char* stem : {"1", "3"}) {
    optics::CodeFrame(sim, bank,
                      {data / "rgb" / (std::string(stem) + ".png"),
                       data / "depth" / (std::string(stem) + ".png"),
                       {},
                       stem},
                      options, dir_ / "c" / "Codedphasecam-27Linear" / (std::string(stem) + ".png"),
                      1);
  }
  for (const char* stem : {"1.png", "3.png"}) {
    const Image a = ReadImage(dir_ / "a" / "Codedphasecam-27Linear" / stem);
    EXPECT_EQ(a.pixels, ReadImage(dir_ / "b" / "Codedphasecam-27Linear" / stem).pixels);
    EXPECT_NE(a.pixels, ReadImage(dir_ / "c" / "Codedphasecam-27Linear" / stem).pixels);
  }
}

// Expects failure with a message containing every text, and no file at out.
void ExpectFailure(const std::string& args, const std::vector<std::string>& texts,
                   const fs::path& out) {
  const CliResult r = RunCli(args);
  EXPECT_NE(r.status, 0) << args;
  for (const std::string& text : texts)
    EXPECT_NE(r.output.find(text), std::string::npos) << "missing '" << text << "' in " << r.output;
  EXPECT_FALSE(fs::exists(out)) << out;
  EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << "not one line: " << r.output;
}

TEST_F(CodeCli, BadInputNamesTheFileAndWritesNothing) {
  WriteImage(dir_ / "rgb.png", testing::Texture(kW, kH, 1));
  WriteDepth(dir_ / "depth.exr", DepthRamp(), 1);
  WriteDepth(dir_ / "small.exr", Image(kW - 1, kH, 1, 1.0f), 1);
  Image bad = DepthRamp();
  bad.At(3, 3) = std::nanf("");
  bad.At(4, 3) = -1.0f;
  bad.At(5, 3) = 0.0f;
  WriteDepth(dir_ / "bad.exr", bad, 1);
  Image zeros = DepthRamp();
  zeros.At(0, 0) = 0.0f;
  WriteDepth(dir_ / "zero.png", zeros, 5000);
  WriteText(dir_ / "cfg.json", "{\"model\": \"layered\", \"colour\": \"srgb\"}");
  const fs::path out = dir_ / "out.png";
  const std::string rgb = " --rgb " + (dir_ / "rgb.png").string();
  const std::string o = " --out " + out.string() + Bank();
  ExpectFailure("code --rgb " + (dir_ / "missing.png").string() + " --depth " +
                    (dir_ / "depth.exr").string() + o,
                {"missing.png", "not found"}, out);
  ExpectFailure("code" + rgb + " --depth " + (dir_ / "small.exr").string() + o,
                {"small.exr", "depth is 23x20 but the RGB image"}, out);
  ExpectFailure("code" + rgb + " --depth " + (dir_ / "bad.exr").string() + o,
                {"bad.exr", "3 of 480 depth values are invalid"}, out);
  ExpectFailure("code" + rgb + " --depth " + (dir_ / "zero.png").string() + o,
                {"zero.png", "1 of 480 depth values are invalid"}, out);
  ExpectFailure("code" + rgb + " --depth " + (dir_ / "depth.exr").string() + " --code-config " +
                    (dir_ / "cfg.json").string() + o,
                {"cfg.json", "colour"}, out);
  ExpectFailure("code" + rgb + " --depth " + (dir_ / "depth.exr").string() + " --bank " +
                    (dir_ / "nobank.npy").string() + " --out " + out.string(),
                {"nobank.npy"}, out);
  // Mapped instead of rejected: succeeds.
  const CliResult mapped =
      RunCli("code" + rgb + " --depth " + (dir_ / "bad.exr").string() + " --invalid-depth far" + o);
  EXPECT_EQ(mapped.status, 0) << mapped.output;
  EXPECT_TRUE(fs::exists(out));

  // Batch: an RGB frame without depth is an error before anything is written; a bad frame
  // fails the run, names its file and leaves no output for that frame.
  const fs::path data = MakeRgbdFolder(dir_ / "nyu", {"1", "2"}, ".exr", 1);
  WriteImage(data / "rgb" / "3.png", testing::Texture(kW, kH, 3));
  ExpectFailure("code --dataset " + data.string() + Bank(), {"no depth map for frame 3"},
                data / "Codedphasecam-27Linear");
  WriteDepth(data / "depth" / "3.exr", bad, 1);
  ExpectFailure("code --dataset " + data.string() + " --threads 1" + Bank(), {"3.exr", "invalid"},
                data / "Codedphasecam-27Linear" / "3.png");
}

}  // namespace
}  // namespace codedvo
