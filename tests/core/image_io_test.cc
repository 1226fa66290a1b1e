#include "core/image_io.h"
#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <thread>

#include <chrono>

#include <fstream>

#include "core/depth_io.h"
#include "core/error.h"
#include "core/srgb.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

Image Ramp(int w, int h, int c) {
  Image image(w, h, c);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = (i % 256) / 255.0f;
  return image;
}

TEST(ImageIo, Png8RoundTripsAndRoundsToNearest) {
  testing::TempDir dir;
  Image image = Ramp(5, 4, 3);
  image.pixels[0] = 0.6f / 255.0f;  // Rounds up to code 1, truncation would give 0.
  WriteImage(dir / "a.png", image);
  ImageFileInfo info;
  const Image back = ReadImage(dir / "a.png", &info);
  EXPECT_EQ(info.bits_per_channel, 8);
  EXPECT_FALSE(info.floating_point);
  ASSERT_EQ(back.pixels.size(), image.pixels.size());
  EXPECT_FLOAT_EQ(back.pixels[0], 1.0f / 255.0f);
  for (size_t i = 1; i < image.pixels.size(); ++i)
    EXPECT_NEAR(back.pixels[i], image.pixels[i], 1e-6);
}

TEST(ImageIo, Png16AndExrKeepPrecision) {
  testing::TempDir dir;
  Image image(3, 2, 3);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = 0.1234567f * (i + 1) / 6.0f;
  ImageWriteOptions sixteen;
  sixteen.png_bits = 16;
  WriteImage(dir / "a.png", image, sixteen);
  WriteImage(dir / "a.exr", image);
  const Image png = ReadImage(dir / "a.png");
  const Image exr = ReadImage(dir / "a.exr");
  for (size_t i = 0; i < image.pixels.size(); ++i) {
    EXPECT_NEAR(png.pixels[i], image.pixels[i], 0.5 / 65535.0 + 1e-7);
    EXPECT_FLOAT_EQ(exr.pixels[i], image.pixels[i]);
  }
}

// png_srgb encodes linear values with the sRGB curve before rounding, at 8 and 16 bits; a
// plain PNG write stores the values as code values.
TEST(ImageIo, PngSrgbEncodesLinearValues) {
  testing::TempDir dir;
  Image image(4, 1, 1);
  image.pixels = {0.0f, 0.18f, 0.5f, 2.0f};
  ImageWriteOptions srgb;
  srgb.png_srgb = true;
  WriteImage(dir / "s8.png", image, srgb);
  srgb.png_bits = 16;
  WriteImage(dir / "s16.png", image, srgb);
  WriteImage(dir / "plain.png", image);
  const Image s8 = ReadImage(dir / "s8.png");
  const Image s16 = ReadImage(dir / "s16.png");
  const Image plain = ReadImage(dir / "plain.png");
  const float expected8[] = {0.0f, 118.0f, 188.0f, 255.0f};
  for (int i = 0; i < 4; ++i) {
    EXPECT_FLOAT_EQ(s8.pixels[i] * 255.0f, expected8[i]) << i;
    const float v = std::min(image.pixels[i], 1.0f);
    EXPECT_NEAR(s16.pixels[i], LinearToSrgb(v), 0.5 / 65535 + 1e-7) << i;
    EXPECT_NEAR(plain.pixels[i], v, 0.5 / 255 + 1e-7) << i;
  }
}

// exr_half writes HALF channels (11 significant bits) unless a value is beyond half's range.
TEST(ImageIo, ExrHalfWhereValuesFit) {
  testing::TempDir dir;
  Image image(2, 1, 3);
  image.pixels = {0.1f, 1.0f / 3.0f, 2.5f, 100.0f, 0.0f, 60000.0f};
  ImageWriteOptions half;
  half.exr_half = true;
  WriteImage(dir / "h.exr", image, half);
  ImageFileInfo info;
  const Image back = ReadImage(dir / "h.exr", &info);
  EXPECT_EQ(info.bits_per_channel, 16);
  EXPECT_TRUE(info.floating_point);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    EXPECT_NEAR(back.pixels[i], image.pixels[i], image.pixels[i] / 2048.0f) << i;
  EXPECT_NE(back.pixels[1], image.pixels[1]);  // Rounded to half: 1/3 is not exact.
  image.pixels[5] = 70000.0f;                  // Beyond half: the file stays float.
  WriteImage(dir / "f.exr", image, half);
  EXPECT_EQ(ReadImage(dir / "f.exr", &info).pixels, image.pixels);
  EXPECT_EQ(info.bits_per_channel, 32);
}

TEST(ImageIo, ReadImageSizeReadsTheHeader) {
  testing::TempDir dir;
  for (const char* name : {"a.png", "a.exr", "a.npy"}) {
    WriteImage(dir / name, Ramp(7, 5, 3));
    int width = 0, height = 0;
    ReadImageSize(dir / name, &width, &height);
    EXPECT_EQ(width, 7) << name;
    EXPECT_EQ(height, 5) << name;
  }
  int width = 0, height = 0;
  EXPECT_THROW(ReadImageSize(dir / "missing.png", &width, &height), Error);
}

// Same pixels give the same bytes whenever they are written: no time stamp in EXR headers. PNG
// compression levels change the bytes, not the pixels.
TEST(ImageIo, FilesAreByteIdenticalAcrossTimeAndLevelsKeepPixels) {
  testing::TempDir dir;
  Image image(16, 8, 3);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = static_cast<float>((i * 37) % 101) / 100.0f;
  WriteImage(dir / "a.exr", image);
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));  // capDate has 1 s resolution.
  WriteImage(dir / "b.exr", image);
  EXPECT_EQ(ReadTextFile(dir / "a.exr"), ReadTextFile(dir / "b.exr"));
  ImageWriteOptions fast;
  fast.png_compression_level = 0;
  WriteImage(dir / "fast.png", image, fast);
  WriteImage(dir / "small.png", image);
  EXPECT_GT(std::filesystem::file_size(dir / "fast.png"),
            std::filesystem::file_size(dir / "small.png"));
  EXPECT_EQ(ReadImage(dir / "fast.png").pixels, ReadImage(dir / "small.png").pixels);
  fast.png_compression_level = 10;
  EXPECT_THROW(WriteImage(dir / "bad.png", image, fast), Error);
}

TEST(Image, CropBorderDropsTheGuardBand) {
  Image image(5, 4, 2);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = static_cast<float>(i);
  const Image inner = CropBorder(image, 1);
  ASSERT_EQ(inner.width, 3);
  ASSERT_EQ(inner.height, 2);
  EXPECT_EQ(inner.At(0, 0, 1), image.At(1, 1, 1));
  EXPECT_EQ(inner.At(2, 1, 0), image.At(3, 2, 0));
  EXPECT_EQ(CropBorder(image, 0).pixels, image.pixels);
  EXPECT_THROW(CropBorder(image, 2), Error);
  EXPECT_THROW(CropBorder(image, -1), Error);
}

TEST(ImageIo, MissingAndCorruptFilesNameTheFile) {
  testing::TempDir dir;
  try {
    ReadImage(dir / "missing.png");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
  }
  {
    std::ofstream out(dir / "corrupt.png", std::ios::binary);
    out << "\x89PNG\r\n\x1a\n garbage";
  }
  EXPECT_THROW(ReadImage(dir / "corrupt.png"), Error);
  EXPECT_THROW(ReadImage(dir / "a.tiff"), Error);
}

TEST(ImageIo, WritesNoFileWhenTheWriteFails) {
  testing::TempDir dir;
  EXPECT_THROW(WriteImage(dir / "a.bmp", Ramp(2, 2, 3)), Error);
  EXPECT_EQ(testing::CountEntries(dir.path()), 0);
}

TEST(DepthIo, Png16UsesTheScaleAndExrUsesChannelZ) {
  testing::TempDir dir;
  Image depth(4, 1, 1);
  depth.pixels = {0.0f, 0.5f, 1.2346f, 6.0f};
  WriteDepth(dir / "d.png", depth, 5000.0);
  WriteDepth(dir / "d.exr", depth, 5000.0);
  const Image png = ReadDepth(dir / "d.png", 5000.0);
  const Image exr = ReadDepth(dir / "d.exr", 1.0);
  EXPECT_FLOAT_EQ(png.pixels[2], 6173.0f / 5000.0f);
  EXPECT_FLOAT_EQ(png.pixels[3], 6.0f);
  EXPECT_EQ(exr.pixels, depth.pixels);
  // The same PNG read as NYU (x1000) gives 5x the metres.
  EXPECT_FLOAT_EQ(ReadDepth(dir / "d.png", 1000.0).pixels[3], 30.0f);
  // An 8-bit PNG is no depth map.
  WriteImage(dir / "rgb.png", Ramp(4, 1, 1));
  EXPECT_THROW(ReadDepth(dir / "rgb.png", 1000.0), Error);
}

}  // namespace
}  // namespace codedvo

namespace codedvo {
namespace {

// Only temporaries (".<stem>.tmp-<pid>-...") of processes that no longer run are removed.
TEST(AtomicFile, RemoveStaleTemporariesKeepsLiveAndForeignFiles) {
  testing::TempDir dir;
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  const std::string d = std::to_string(dead);
  const std::vector<std::string> kept = {".a.tmp-" + std::to_string(getpid()) + "-1-2.png",
                                         "a.tmp-" + d + "-1-2.png", ".a.tmp-x" + d + "-1.png",
                                         ".hidden", "a.png"};
  for (const std::string& name : kept)
    WriteTextFileAtomically(dir / name, "x");
  WriteTextFileAtomically(dir / (".a.tmp-" + d + "-1-2.png"), "x");
  WriteTextFileAtomically(dir / (".000001.tmp-" + d + "-3-4.exr"), "x");
  EXPECT_EQ(RemoveStaleTemporaries(dir.path()), 2);
  for (const std::string& name : kept)
    EXPECT_TRUE(std::filesystem::exists(dir / name)) << name;
  EXPECT_EQ(RemoveStaleTemporaries(dir / "missing"), 0);
}

}  // namespace
}  // namespace codedvo

namespace codedvo {
namespace {

// A set commits all of its files or none; a writer's error names the target, not the temporary.
TEST(AtomicFile, FileSetCommitsAllOrNothing) {
  testing::TempDir dir;
  {
    AtomicFileSet set;
    set.Write(dir / "a.txt",
              [](const std::filesystem::path& temp) { WriteTextFileAtomically(temp, "a"); });
    const std::string error = testing::ErrorOf([&] {
      set.Write(dir / "b.txt",
                [](const std::filesystem::path& temp) { ThrowFileError(temp, "disk full"); });
    });
    EXPECT_EQ(error, (dir / "b.txt").string() + ": disk full");
  }  // Never committed.
  EXPECT_EQ(testing::CountEntries(dir.path()), 0);
  AtomicFileSet set;
  for (const char* name : {"a.txt", "b.txt"})
    set.Write(dir / name,
              [&](const std::filesystem::path& temp) { WriteTextFileAtomically(temp, name); });
  EXPECT_EQ(testing::CountEntries(dir.path()), 2);  // The two temporaries.
  EXPECT_FALSE(std::filesystem::exists(dir / "a.txt"));
  set.Commit();
  EXPECT_EQ(ReadTextFile(dir / "a.txt"), "a.txt");
  EXPECT_EQ(ReadTextFile(dir / "b.txt"), "b.txt");
  EXPECT_EQ(testing::CountEntries(dir.path()), 2);
}

}  // namespace
}  // namespace codedvo
