// Every class of bad input, run through the codedvo binary (CODEDVO_CLI) from one table: each
// must print exactly one line on stderr, "codedvo: error: ..." naming the file or flag and the
// problem, and exit 2 for a bad command line or 1 for bad data, without writing its output. The
// README's "Bad input and exit status" table lists the same classes.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/image_io.h"
#include "core/npy.h"
#include "tests/core/png_fixtures.h"
#include "tests/core/test_dir.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;

const fs::path kBank = fs::path(CODEDVO_SHARED_DIR) / "reference/codedvo/phasecam-psfs-27.npy";

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// A .npy file with a hand-written shape (e.g. "-64, -48") and data_bytes zero bytes of data.
void WriteRawNpy(const fs::path& path, const std::string& shape, size_t data_bytes) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + shape + "), }";
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header.push_back('\n');
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes.push_back(static_cast<char>(header.size() & 0xff));
  bytes.push_back(static_cast<char>(header.size() >> 8));
  WriteBytes(path, bytes + header + std::string(data_bytes, '\0'));
}

void PutBigEndian32(uint32_t v, std::string* bytes, size_t at) {
  for (int i = 0; i < 4; ++i)
    (*bytes)[at + i] = static_cast<char>((v >> (24 - 8 * i)) & 0xff);
}

// A valid 4x4 PNG whose IHDR (with a correct CRC) claims width x height.
void WriteLyingPng(const fs::path& path, uint32_t width, uint32_t height) {
  WriteImage(path, Image(4, 4, 3, 0.5f));
  std::string bytes = ReadTextFile(path);
  PutBigEndian32(width, &bytes, 16);  // IHDR data starts at 8 + 8.
  PutBigEndian32(height, &bytes, 20);
  const uint32_t crc = Crc32(reinterpret_cast<const unsigned char*>(bytes.data()) + 12, 17);
  PutBigEndian32(crc, &bytes, 29);
  WriteBytes(path, bytes);
}

// A one-quad glTF (quad.bin: 4 float VEC3 positions, 6 uint16 indices), changed by edit.
void WriteQuadGltf(const fs::path& path, const std::function<void(nlohmann::json*)>& edit) {
  const float positions[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const uint16_t indices[6] = {0, 1, 2, 0, 2, 3};
  std::string bin(reinterpret_cast<const char*>(positions), sizeof(positions));
  bin.append(reinterpret_cast<const char*>(indices), sizeof(indices));
  WriteBytes(path.parent_path() / "quad.bin", bin);
  nlohmann::json doc = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"uri", "quad.bin"}, {"byteLength", 60}}}},
      {"bufferViews",
       {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
        {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 12}}}},
      {"accessors",
       {{{"bufferView", 0},
         {"componentType", 5126},
         {"count", 4},
         {"type", "VEC3"},
         {"min", {0, 0, 0}},
         {"max", {1, 1, 0}}},
        {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
      {"nodes", {{{"mesh", 0}}}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  edit(&doc);
  WriteBytes(path, doc.dump());
}

// The small inputs every row may use: a 32x24 RGB frame, its depth, and two trajectories.
void WriteCommonInputs(const fs::path& dir) {
  WriteImage(dir / "rgb.png", Image(32, 24, 3, 0.25f));
  WriteNpy(dir / "depth.npy", {24, 32}, std::vector<float>(24 * 32, 1.5f));
  std::ofstream traj(dir / "t.txt");
  traj << "1 0 0 0 0 0 0 1\n2 1 0 0 0 0 0 1\n3 2 1 0 0 0 0 1\n4 0 1 1 0 0 0 1\n";
  traj.close();
  WriteBytes(dir / "afile", "not a folder");
}

struct BadInput {
  std::string name;                           // What is wrong (the README table's row).
  std::string args;                           // Arguments; run in the table's folder.
  std::function<void(const fs::path&)> make;  // Writes the row's input files, or null.
  int status;                                 // 2: bad command line; 1: bad data.
  std::string message;                        // Expected in the one line.
  std::string absent = "";                    // An output that must not exist afterwards.
};

std::string Code(const std::string& rgb, const std::string& depth, const std::string& more = "") {
  return "code --rgb " + rgb + " --depth " + depth + " --bank '" + kBank.string() + "' " + more +
         " --out coded.png";
}

const std::string kRender =
    "render --scene builtin:livingroom --trajectory builtin:handheld --spp 1 --quiet ";

std::vector<BadInput> UsageRows() {
  return {
      {"no subcommand", "", nullptr, 2, "a subcommand is required (psf, code,"},
      {"unknown flag", "code --bogus 1", nullptr, 2, "--bogus"},
      {"missing value", "render --scene", nullptr, 2, "--scene: a value is required"},
      {"missing required input", "table", nullptr, 2, "records is required"},
      {"not an integer", kRender + "--frames abc --out r", nullptr, 2,
       "--frames: 'abc' is not an integer", "r"},
      {"not a number", "eval depth --gt depth.npy --pred depth.npy --max-depth x", nullptr, 2,
       "--max-depth: 'x' is not a number"},
      {"negative frame count", kRender + "--frames -3 --out r", nullptr, 2,
       "--frames: must be >= 0, got -3", "r"},
      {"negative thread count (code)", Code("rgb.png", "depth.npy", "--threads -1"), nullptr, 2,
       "--threads: must be in [0, 1024], got -1", "coded.png"},
      {"negative thread count (render)", kRender + "--frames 1 --threads -1 --out r", nullptr, 2,
       "--threads: must be in [0, 1024], got -1", "r"},
      {"non-positive exposure", Code("rgb.png", "depth.npy", "--exposure -1"), nullptr, 2,
       "--exposure: must be > 0, got -1", "coded.png"},
      {"zero depth scale", Code("rgb.png", "depth.npy", "--depth-scale 0"), nullptr, 2,
       "--depth-scale: code options: depth_scale must be positive and finite, got 0", "coded.png"},
      {"FFT size above its limit", Code("rgb.png", "depth.npy", "--fft-size 100000"), nullptr, 2,
       "--fft-size: fft_size must be 0 (automatic) or in [2, 4096], got 100000", "coded.png"},
      {"depth count above its limit", kRender + "--frames 1 --depth-count 100000 --out r", nullptr,
       2, "--depth-count: must be in [1, 1024], got 100000", "r"},
      {"render size above the pixel limit",
       kRender + "--frames 1 --width 16000 --height 16000 --out r", nullptr, 2,
       "16000x16000 = 256000000 pixels, above the limit of 134217728", "r"},
      {"malformed shard", kRender + "--frames 1 --shard 3/2 --out r", nullptr, 2,
       "--shard '3/2': need 0 <= i < N", "r"},
  };
}

std::vector<BadInput> FileRows() {
  return {
      {"missing file", Code("nope.png", "depth.npy"), nullptr, 1, "nope.png: file not found",
       "coded.png"},
      {"PNG cut in its header (libpng would print its own line)", Code("cut.png", "depth.npy"),
       [](const fs::path& d) {
         WriteBytes(d / "cut.png", ReadTextFile(d / "rgb.png").substr(0, 60));
       },
       1, "cut.png: corrupt or truncated image: PNG ends after 60 bytes", "coded.png"},
      {"PNG cut in its pixels", Code("cut2.png", "depth.npy"),
       [](const fs::path& d) {
         const std::string png = ReadTextFile(d / "rgb.png");
         WriteBytes(d / "cut2.png", png.substr(0, png.size() - 20));
       },
       1, "cut2.png: corrupt or truncated image: PNG chunk IDAT", "coded.png"},
      {"PNG with a corrupt zlib stream (valid CRCs; libpng would print its own line)",
       Code("badz.png", "depth.npy"),
       [](const fs::path& d) { WriteBytes(d / "badz.png", testing::CorruptZlibPng(32, 24)); }, 1,
       "badz.png: corrupt or truncated image: IDAT: invalid distance code", "coded.png"},
      {"PNG header claiming 100000x100000", Code("huge.png", "depth.npy"),
       [](const fs::path& d) { WriteLyingPng(d / "huge.png", 100000, 100000); }, 1,
       "huge.png: the image is 100000x100000 pixels, above the limit of 65536 pixels per side",
       "coded.png"},
      {".npy shape product overflows", Code("rgb.png", "big.npy"),
       [](const fs::path& d) { WriteRawNpy(d / "big.npy", "4294967296, 4294967296", 64); }, 1,
       "big.npy: npy shape 4294967296x4294967296 has more than the limit of 536870912 values",
       "coded.png"},
      {".npy shape with negative sizes (eval depth)", "eval depth --gt neg.npy --pred neg.npy",
       [](const fs::path& d) { WriteRawNpy(d / "neg.npy", "-64, -48", 3072 * 4); }, 1,
       "neg.npy: npy header has a bad shape '-64, -48'"},
      {".npy of 0x0", Code("rgb.png", "empty.npy"),
       [](const fs::path& d) { WriteRawNpy(d / "empty.npy", "0, 0", 0); }, 1,
       "empty.npy: the array is 0x0 pixels, empty", "coded.png"},
      {"NaN and negative depth", Code("rgb.png", "nan.npy"),
       [](const fs::path& d) {
         std::vector<float> depth(24 * 32, 1.5f);
         depth[3] = std::numeric_limits<float>::quiet_NaN();
         depth[5] = -1.0f;
         WriteNpy(d / "nan.npy", {24, 32}, depth);
       },
       1, "nan.npy: 2 of 768 depth values are invalid (0, negative, NaN or inf)", "coded.png"},
      {"mismatched image sizes", Code("rgb.png", "small.npy"),
       [](const fs::path& d) {
         WriteNpy(d / "small.npy", {4, 4}, std::vector<float>(16, 1));
       },
       1, "small.npy", "coded.png"},
      {"malformed trajectory", "eval ate --gt bad.txt --est t.txt",
       [](const fs::path& d) { WriteBytes(d / "bad.txt", "1 0 0 zero 0 0 0 1\n"); }, 1,
       "bad.txt:1"},
      {"unknown config key", "psf --config unknown.json --out bank.exr",
       [](const fs::path& d) { WriteBytes(d / "unknown.json", "{\"focus_distanse_m\": 1}"); }, 1,
       "unknown.json: unknown key 'focus_distanse_m'", "bank.exr"},
      {"integer option out of its type's range (make fuzz found this)",
       Code("rgb.png", "depth.npy", "--code-config seed.json"),
       [](const fs::path& d) { WriteBytes(d / "seed.json", "{\"noise\": {\"seed\": 6.6e25}}"); }, 1,
       "seed.json: key 'noise.seed': 6.6e+25 is not an integer in [0, 18446744073709551615]",
       "coded.png"},
      {"EXR attribute claiming more bytes than the file", "plot depth --gt claim.exr --out o.png",
       [](const fs::path& d) {
         ImageWriteOptions options;
         options.string_attributes["note"] = "hello";
         WriteImage(d / "claim.exr", Image(4, 3, 1, 1.0f), options);
         std::string bytes = ReadTextFile(d / "claim.exr");
         const size_t at = bytes.find(std::string("note\0string\0", 12)) + 12;
         bytes.replace(at, 4, std::string("\xff\xff\xff\x7f", 4));
         WriteBytes(d / "claim.exr", bytes);
       },
       1, "claim.exr: EXR attribute 'note' claims 2147483647 bytes", "o.png"},
      {"number out of JSON's range", "psf --config inf.json --out bank.exr",
       [](const fs::path& d) { WriteBytes(d / "inf.json", "{\"focus_distance_m\": 1e400}"); }, 1,
       "inf.json: invalid JSON", "bank.exr"},
  };
}

std::vector<BadInput> OutputRows() {
  return {
      {"output folder not writable",
       "code --rgb rgb.png --depth depth.npy --bank '" + kBank.string() + "' --out /sys/coded.png",
       nullptr, 1, "/sys/coded.png: cannot write image: Permission denied"},
      {"record path is a folder", "eval ate --gt t.txt --est t.txt --record rec",
       [](const fs::path& d) { fs::create_directories(d / "rec"); }, 1,
       "rec: cannot write file: Is a directory"},
      {"scene export into an unwritable folder", "scene export builtin:livingroom /sys/x.glb",
       nullptr, 1, "/sys/x.glb: cannot encode texture"},
      {"scene export whose record cannot be written", "scene export builtin:livingroom scene.glb",
       [](const fs::path& d) { fs::create_directories(d / "scene.json"); }, 1,
       "scene.json: cannot write file: Is a directory", "scene.glb"},
      {"output below a file (example)", "example --out afile/x", nullptr, 1,
       "afile/x/rgb: cannot create folder: Not a directory"},
      {"output below a file (render)", kRender + "--frames 1 --width 16 --height 12 --out afile/x",
       nullptr, 1, "afile/x: cannot create folder: Not a directory"},
      {"depth grid above the pixel limit", "plot depth --gt tall.npy --out grid.png",
       [](const fs::path& d) {
         WriteNpy(d / "tall.npy", {20000, 1}, std::vector<float>(20000, 1));
       },
       1, "grid.png: the depth grid is", "grid.png"},
  };
}

std::vector<BadInput> GltfRows() {
  const auto scene = [](const std::string& name, std::function<void(nlohmann::json*)> edit,
                        const std::string& message) {
    return BadInput{name, "scene info " + name + ".gltf",
                    [name, edit](const fs::path& d) { WriteQuadGltf(d / (name + ".gltf"), edit); },
                    1, name + ".gltf: " + message};
  };
  return {
      scene(
          "count", [](nlohmann::json* j) { (*j)["accessors"][0]["count"] = 1000000000; },
          "accessor 0 has 1000000000 elements, above the limit of 67108864"),
      scene(
          "float_indices",
          [](nlohmann::json* j) {
            (*j)["accessors"][1]["componentType"] = 5126;
            (*j)["accessors"][1]["count"] = 3;
          },
          "accessor 1 holds a primitive's indices but is not an unsigned byte, short or int"),
      scene(
          "stride", [](nlohmann::json* j) { (*j)["bufferViews"][0]["byteStride"] = 4; },
          "accessor 0: bufferView 0 has byteStride 4, smaller than the accessor's 12-byte"),
      scene(
          "view_past_end", [](nlohmann::json* j) { (*j)["bufferViews"][1]["byteLength"] = 100; },
          "bufferView 1 (bytes 48..148) runs past the end of buffer 0 (60 bytes)"),
      {"glTF texture claiming 100000x100000", "scene info tex.gltf",
       [](const fs::path& d) {
         WriteLyingPng(d / "huge_texture.png", 100000, 100000);
         WriteQuadGltf(d / "tex.gltf", [](nlohmann::json* j) {
           (*j)["images"] = {{{"uri", "huge_texture.png"}}};
           (*j)["textures"] = {{{"source", 0}}};
           (*j)["materials"] = {{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}};
           (*j)["meshes"][0]["primitives"][0]["material"] = 0;
         });
       },
       1, "the texture is 100000x100000 pixels, above the limit of 65536 pixels per side"},
  };
}

// A one-frame sequence folder (codedvo example, 64 x 48) at d / name, changed by edit.
std::function<void(const fs::path&)> OdometrySeq(const std::string& name,
                                                 const std::function<void(const fs::path&)>& edit) {
  return [name, edit](const fs::path& d) {
    const std::string cmd = std::string(CODEDVO_CLI) + " example --width 64 --height 48 --out '" +
                            (d / name).string() + "' > /dev/null";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    edit(d / name);
  };
}

std::vector<BadInput> OdometryRows() {
  const auto odometry = [](const std::string& seq, const std::string& more = "") {
    return "odometry --quiet --seq " + seq + " --out " + seq + "-traj.txt " + more;
  };
  const auto both_depths = [](const fs::path& seq, const Image& depth) {
    WriteImage(seq / "depth/000000.exr", depth);
    ImageWriteOptions png16;
    png16.png_bits = 16;
    WriteImage(seq / "depth/000000.png", depth, png16);
  };
  return {
      {"odometry: a frame without depth", odometry("odo1"),
       OdometrySeq("odo1",
                   [](const fs::path& s) {
                     fs::remove(s / "depth/000000.exr");
                     fs::remove(s / "depth/000000.png");
                   }),
       1, "000000", "odo1-traj.txt"},
      {"odometry: depth and RGB sizes differ", odometry("odo2"),
       OdometrySeq("odo2", [&](const fs::path& s) { both_depths(s, Image(32, 24, 1, 1.0f)); }), 1,
       "depth is 32x24 but its colour image", "odo2-traj.txt"},
      {"odometry: all depth invalid", odometry("odo3"),
       OdometrySeq("odo3", [&](const fs::path& s) { both_depths(s, Image(64, 48, 1, 0.0f)); }), 1,
       "no valid depth pixel", "odo3-traj.txt"},
      {"odometry: an RGB folder with no frames", odometry("odo4", "--rgb empty"),
       OdometrySeq("odo4",
                   [](const fs::path& s) { fs::create_directories(s.parent_path() / "empty"); }),
       1, "empty: no frame 000000", "odo4-traj.txt"},
      {"odometry: unknown config key", odometry("odo5", "--config odo5.json"),
       OdometrySeq("odo5",
                   [](const fs::path& s) {
                     WriteBytes(s.parent_path() / "odo5.json", "{\"dense\": {\"bogus\": 1}}");
                   }),
       1, "unknown key 'dense.bogus'", "odo5-traj.txt"},
  };
}

struct CliRun {
  int status = -1;
  std::string out, err;
};

CliRun RunIn(const fs::path& dir, const std::string& args) {
  const std::string command = "cd '" + dir.string() + "' && " + std::string(CODEDVO_CLI) + " " +
                              args + " >stdout.txt 2>stderr.txt";
  const int raw = std::system(command.c_str());
  CliRun run;
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  run.out = ReadTextFile(dir / "stdout.txt");
  run.err = ReadTextFile(dir / "stderr.txt");
  return run;
}

TEST(BadInput, EveryClassGivesOneLineAndItsExitStatus) {
  testing::TempDir dir;
  WriteCommonInputs(dir.path());
  std::vector<BadInput> rows;
  for (const auto& part : {UsageRows(), FileRows(), OutputRows(), GltfRows(), OdometryRows()})
    rows.insert(rows.end(), part.begin(), part.end());
  EXPECT_GE(rows.size(), 35u);
  for (const BadInput& row : rows) {
    SCOPED_TRACE(row.name + ": codedvo " + row.args);
    if (row.make) row.make(dir.path());
    const CliRun run = RunIn(dir.path(), row.args);
    EXPECT_EQ(run.status, row.status) << run.err;
    // Exactly one line, with the prefix: no libpng or CLI11 lines before or after it.
    EXPECT_FALSE(run.err.empty());
    if (run.err.empty()) continue;
    EXPECT_EQ(run.err.find('\n'), run.err.size() - 1) << run.err;
    EXPECT_EQ(run.err.rfind("codedvo: error: ", 0), 0u) << run.err;
    EXPECT_NE(run.err.find(row.message), std::string::npos) << run.err;
    EXPECT_EQ(run.err.find(".tmp-"), std::string::npos) << "names a temporary file: " << run.err;
    EXPECT_EQ(run.err.find(".texture-"), std::string::npos) << run.err;
    if (!row.absent.empty()) {
      EXPECT_FALSE(fs::exists(dir / row.absent)) << row.absent;
    }
  }
}

TEST(BadInput, HelpAndVersionStillExitZero) {
  testing::TempDir dir;
  EXPECT_EQ(RunIn(dir.path(), "--help").status, 0);
  const CliRun version = RunIn(dir.path(), "--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_EQ(version.out.rfind("codedvo ", 0), 0u) << version.out;
}

}  // namespace
}  // namespace codedvo
