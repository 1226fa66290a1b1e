// ReadFloatScanlineExr (core/exr_float_reader.h): the same values as OpenEXR for every
// compression and channel set it takes, including odd heights and chunks stored raw; the
// other files left to OpenEXR; and damaged files refused with one error naming the file.
#include "core/exr_float_reader.h"

#include <gtest/gtest.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/exr_scanline.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

// Smooth values (which ZIP compresses) or random bits (which it cannot: OpenEXR then stores the
// chunk raw).
Image Values(int width, int height, int channels, bool random) {
  Image image(width, height, channels);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(-100.0f, 100.0f);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = random ? uniform(rng) : 2.0f + std::sin(0.01f * static_cast<float>(i));
  return image;
}

// Writes image with OpenEXR itself: float channels named as given, this compression.
void WriteExr(const fs::path& path, const Image& image, const std::vector<std::string>& names,
              Imf::Compression compression) {
  Imf::Header header(image.width, image.height);
  header.compression() = compression;
  std::vector<std::vector<float>> planes(names.size());
  Imf::FrameBuffer frame;
  for (size_t c = 0; c < names.size(); ++c) {
    header.channels().insert(names[c], Imf::Channel(Imf::FLOAT));
    frame.insert(
        names[c],
        Imf::Slice(Imf::FLOAT, const_cast<char*>(reinterpret_cast<const char*>(&image.pixels[c])),
                   sizeof(float) * names.size(),
                   sizeof(float) * names.size() * static_cast<size_t>(image.width)));
  }
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(frame);
  file.writePixels(image.height);
}

Image ReadFast(const fs::path& path, ImageFileInfo* info = nullptr) {
  Image image;
  EXPECT_TRUE(ReadFloatScanlineExr(path, CheckExrHeader(path), &image, info));
  return image;
}

Image ReadWithOpenExr(const fs::path& path) {
  Image image;
  EXPECT_TRUE(ReadScanlineExr(path, &image, nullptr));
  return image;
}

TEST(ExrFloatReader, ReadsWhatOpenExrReadsForEachCompressionAndChannelSet) {
  testing::TempDir dir;
  const std::vector<std::vector<std::string>> channel_sets = {
      {"Z"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
  const std::vector<Imf::Compression> compressions = {Imf::NO_COMPRESSION, Imf::ZIPS_COMPRESSION,
                                                      Imf::ZIP_COMPRESSION};
  for (const auto& names : channel_sets)
    for (const Imf::Compression compression : compressions)
      for (const bool random : {false, true}) {
        const std::string name = std::to_string(names.size()) + "-" + std::to_string(compression) +
                                 (random ? "-random" : "") + ".exr";
        SCOPED_TRACE(name);
        // 37 lines: two whole ZIP chunks of 16 and a short one of 5.
        const Image written = Values(23, 37, static_cast<int>(names.size()), random);
        WriteExr(dir / name, written, names, compression);
        ImageFileInfo info;
        const Image fast = ReadFast(dir / name, &info);
        EXPECT_EQ(fast.width, 23);
        EXPECT_EQ(fast.height, 37);
        EXPECT_EQ(fast.channels, static_cast<int>(names.size()));
        EXPECT_EQ(fast.pixels, written.pixels);
        EXPECT_EQ(fast.pixels, ReadWithOpenExr(dir / name).pixels);
        EXPECT_EQ(info.bits_per_channel, 32);
        EXPECT_EQ(info.channel_names.front(), names.size() == 1 ? "Z" : "R");
      }
}

TEST(ExrFloatReader, ReadImageAndReadDepthUseItForTheFilesWeWrite) {
  testing::TempDir dir;
  const Image depth = Values(40, 30, 1, false);
  ImageWriteOptions options;
  options.channel_names = {"Z"};
  WriteImage(dir / "depth.exr", depth, options);  // OpenImageIO's writer, ZIP.
  EXPECT_EQ(CheckExrHeader(dir / "depth.exr").compression, 3);
  EXPECT_EQ(ReadFast(dir / "depth.exr").pixels, depth.pixels);
  EXPECT_EQ(ReadImage(dir / "depth.exr").pixels, depth.pixels);
}

TEST(ExrFloatReader, LeavesHalfAndOtherCompressionsToOpenExr) {
  testing::TempDir dir;
  const Image image = Values(8, 8, 3, false);
  ImageWriteOptions half;
  half.exr_half = true;
  WriteImage(dir / "half.exr", image, half);
  WriteExr(dir / "piz.exr", image, {"R", "G", "B"}, Imf::PIZ_COMPRESSION);
  WriteExr(dir / "xyz.exr", image, {"X", "Y", "Z"}, Imf::ZIP_COMPRESSION);
  for (const char* name : {"half.exr", "piz.exr", "xyz.exr"}) {
    SCOPED_TRACE(name);
    Image untouched(1, 1, 1, 5.0f);
    EXPECT_FALSE(ReadFloatScanlineExr(dir / name, CheckExrHeader(dir / name), &untouched, nullptr));
    EXPECT_EQ(untouched.pixels, std::vector<float>{5.0f});
  }
  // ReadImage still reads them, through OpenEXR.
  EXPECT_EQ(ReadImage(dir / "piz.exr").pixels, image.pixels);
}

std::string FileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(ExrFloatReader, DamagedChunksGiveOneErrorNamingTheFile) {
  testing::TempDir dir;
  // Quarter steps: ZIP shrinks every chunk, so every chunk is inflated (raw chunks hold no
  // check that a flipped byte could fail).
  Image steps(64, 40, 1);
  for (size_t i = 0; i < steps.pixels.size(); ++i)
    steps.pixels[i] = 0.25f * static_cast<float>(i % 17);
  WriteExr(dir / "good.exr", steps, {"Z"}, Imf::ZIP_COMPRESSION);
  const std::string good = FileBytes(dir / "good.exr");
  const ExrLayout layout = CheckExrHeader(dir / "good.exr");
  const size_t first_chunk = layout.table_offset + 3 * 8;  // Three chunks of 16, 16 and 8 lines.
  struct Damage {
    const char* name;
    size_t at;
    char value;
    const char* message;
  };
  const std::vector<Damage> damages = {
      {"line.exr", first_chunk, 9, "chunk 0 holds line 9, not 0"},
      {"size.exr", first_chunk + 7, 0x7f, "chunk 0 claims"},
      {"data.exr", first_chunk + 8 + 40, 0x55, "chunk 0 does not inflate"},
      {"table.exr", layout.table_offset + 7, 0x40, "chunk 0 starts past the end"},
  };
  for (const Damage& d : damages) {
    SCOPED_TRACE(d.name);
    std::string bytes = good;
    bytes[d.at] = static_cast<char>(bytes[d.at] ^ d.value);
    WriteBytes(dir / d.name, bytes);
    const std::string error = ErrorOf([&] { ReadImage(dir / d.name); });
    EXPECT_NE(error.find((dir / d.name).string() + ": corrupt or truncated image: "),
              std::string::npos)
        << error;
    EXPECT_NE(error.find(d.message), std::string::npos) << error;
  }
  // Cut inside the last chunk: the table still fits, the chunk does not.
  WriteBytes(dir / "cut.exr", good.substr(0, good.size() - 10));
  const std::string error = ErrorOf([&] { ReadImage(dir / "cut.exr"); });
  EXPECT_NE(error.find("chunk 2 claims"), std::string::npos) << error;
}

}  // namespace
}  // namespace codedvo
