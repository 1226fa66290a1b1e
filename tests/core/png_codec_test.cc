// The libpng-based PNG reader (core/png_codec.h): damaged files give one Error naming the file
// and write nothing to stderr (libpng's default handler would print "libpng error: ..."), the
// colour types and depths decode to the values OpenImageIO gave, and a size query reads only the
// header. The fixtures are built here, chunk by chunk (tests/core/png_fixtures.h).
#include "core/png_codec.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/image_io.h"
#include "tests/core/png_fixtures.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;
using testing::IhdrData;
using testing::PngChunk;
using testing::PngFile;
using testing::Scanlines;
using testing::StderrDuring;
using testing::StoredZlib;

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The error ReadImage(path) throws, checked to be one line and to leave stderr empty.
std::string SilentReadError(const fs::path& path) {
  std::string error;
  const std::string printed = StderrDuring([&] { error = ErrorOf([&] { ReadImage(path); }); });
  EXPECT_EQ(printed, "") << "libpng printed for " << path;
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  return error;
}

Image Decode(const std::string& png, PngInfo* info = nullptr) {
  return DecodePng(reinterpret_cast<const unsigned char*>(png.data()), png.size(), "mem.png", info);
}

std::vector<float> Codes8(const std::vector<int>& codes) {
  std::vector<float> values;
  for (int code : codes)
    values.push_back(static_cast<float>(code) / 255.0f);
  return values;
}

TEST(PngCodec, CorruptZlibStreamIsOneErrorAndPrintsNothing) {
  testing::TempDir dir;
  WriteBytes(dir / "badz.png", testing::CorruptZlibPng(7, 5));
  EXPECT_EQ(
      SilentReadError(dir / "badz.png"),
      (dir / "badz.png").string() + ": corrupt or truncated image: IDAT: invalid distance code");
}

TEST(PngCodec, ShortZlibStreamIsOneErrorAndPrintsNothing) {
  testing::TempDir dir;
  WriteBytes(dir / "short.png", testing::ShortZlibPng(7, 5));
  EXPECT_EQ(SilentReadError(dir / "short.png"),
            (dir / "short.png").string() + ": corrupt or truncated image: Not enough image data");
}

// Truncation, CRC failures (critical and ancillary chunks) and a missing IEND: all one silent
// line naming the file.
TEST(PngCodec, DamagedChunksAreOneErrorAndPrintNothing) {
  testing::TempDir dir;
  const std::string text = PngChunk("tEXt", std::string("Comment\0ok", 10));
  const std::string good =
      PngFile(IhdrData(4, 2, 8, 0), StoredZlib(Scanlines("abcdefgh", 4)), text);
  WriteBytes(dir / "good.png", good);
  EXPECT_EQ(ReadImage(dir / "good.png").pixels, Codes8({'a', 'b', 'c', 'd', 'e', 'f', 'g', 'h'}));
  const size_t idat = good.find("IDAT") - 4;
  // The reason after "<file>: corrupt or truncated image: ".
  const auto damaged = [&](const std::string& name, const std::string& bytes) {
    WriteBytes(dir / name, bytes);
    const std::string e = SilentReadError(dir / name);
    const std::string prefix = (dir / name).string() + ": corrupt or truncated image: ";
    EXPECT_EQ(e.rfind(prefix, 0), 0u) << e;
    return e.substr(std::min(prefix.size(), e.size()));
  };
  std::string bad_text = good;
  bad_text[33 + 8 + 2] ^= 0x20;  // Inside the tEXt data, its CRC unchanged.
  EXPECT_EQ(damaged("text.png", bad_text), "tEXt: CRC error");
  std::string bad_idat = good;
  bad_idat[good.size() - 12 - 1] ^= 0x01;  // IDAT's CRC (its data would fail zlib's Adler-32).
  EXPECT_EQ(damaged("idat.png", bad_idat), "IDAT: CRC error");
  EXPECT_EQ(damaged("cut.png", good.substr(0, idat + 20)),
            "PNG chunk IDAT at byte " + std::to_string(idat) + " needs " +
                std::to_string(good.size() - 12 - idat) + " bytes, the file has 20 left " +
                "(truncated file)");
  EXPECT_EQ(damaged("noend.png", good.substr(0, good.size() - 12)),
            "PNG ends after " + std::to_string(good.size() - 12) +
                " bytes without an IEND chunk (truncated file)");
  EXPECT_EQ(damaged("gif.png", "GIF89a"), "not a PNG file (bad signature)");
}

TEST(PngCodec, MessagesStartWithTheGivenName) {
  const std::string png = testing::CorruptZlibPng(2, 2);
  std::string error;
  const std::string printed = StderrDuring([&] {
    error = ErrorOf([&] {
      DecodePng(reinterpret_cast<const unsigned char*>(png.data()), png.size(), "image[3] 't.png'");
    });
  });
  EXPECT_EQ(printed, "");
  EXPECT_EQ(error, "image[3] 't.png': corrupt or truncated image: IDAT: invalid distance code");
  const std::string huge = PngFile(IhdrData(100000, 2, 8, 0), StoredZlib(""));
  EXPECT_EQ(ErrorOf([&] {
              DecodePng(reinterpret_cast<const unsigned char*>(huge.data()), huge.size(), "t",
                        nullptr, "the texture");
            }),
            "t: the texture is 100000x2 pixels, above the limit of 65536 pixels per side");
}

// Every 8-bit code gives code / 255.0f, the float ReadImage documents (SrgbToLinearTable and
// others index by it).
TEST(PngCodec, EightBitCodesGiveTheSameFloatAsADivision) {
  std::string row;
  std::vector<int> codes;
  for (int code = 0; code < 256; ++code) {
    row += static_cast<char>(code);
    codes.push_back(code);
  }
  PngInfo info;
  const Image image =
      Decode(PngFile(IhdrData(256, 1, 8, 0), StoredZlib(Scanlines(row, 256))), &info);
  EXPECT_EQ(image.pixels, Codes8(codes));
  EXPECT_EQ(info.channels, 1);
  EXPECT_EQ(info.bits_per_channel, 8);
}

// A 2-bit palette with tRNS for two of its three entries: RGBA, alpha 255 for the third.
TEST(PngCodec, PaletteWithTrnsGivesRgba) {
  testing::TempDir dir;
  const std::string plte(
      "\xff\x00\x00"
      "\x00\x80\xff"
      "\x0a\x14\x1e",
      9);
  const std::string chunks = PngChunk("PLTE", plte) + PngChunk("tRNS", std::string("\x00\x80", 2));
  // Rows of indices 0 1 2 and 2 1 0, two bits each, most significant first.
  WriteBytes(dir / "p.png",
             PngFile(IhdrData(3, 2, 2, 3), StoredZlib(Scanlines("\x18\x90", 1)), chunks));
  ImageFileInfo info;
  const Image image = ReadImage(dir / "p.png", &info);
  ASSERT_EQ(image.channels, 4);
  EXPECT_EQ(image.pixels, Codes8({255, 0,  0,  0,   0, 128, 255, 128, 10,  20, 30, 255,  //
                                  10,  20, 30, 255, 0, 128, 255, 128, 255, 0,  0,  0}));
  EXPECT_EQ(info.bits_per_channel, 8);
  EXPECT_FALSE(info.floating_point);
  EXPECT_EQ(info.channel_names, (std::vector<std::string>{"R", "G", "B", "A"}));
  // Without tRNS: RGB.
  const std::string plain =
      PngFile(IhdrData(3, 2, 2, 3), StoredZlib(Scanlines("\x18\x90", 1)), PngChunk("PLTE", plte));
  EXPECT_EQ(Decode(plain).channels, 3);
}

TEST(PngCodec, SixteenBitGreyKeepsItsCodes) {
  testing::TempDir dir;
  WriteBytes(dir / "g16.png",
             PngFile(IhdrData(3, 1, 16, 0),
                     StoredZlib(Scanlines(std::string("\x12\x34\xff\xfe\x00\x01", 6), 6))));
  ImageFileInfo info;
  const Image image = ReadImage(dir / "g16.png", &info);
  EXPECT_EQ(image.pixels, (std::vector<float>{0x1234 / 65535.0f, 0xfffe / 65535.0f, 1 / 65535.0f}));
  EXPECT_EQ(info.bits_per_channel, 16);
  EXPECT_EQ(info.channel_names, (std::vector<std::string>{"Y"}));
}

TEST(PngCodec, GreyAlphaIsYAndA) {
  testing::TempDir dir;
  WriteBytes(dir / "ga.png", PngFile(IhdrData(2, 1, 8, 4),
                                     StoredZlib(Scanlines(std::string("\x0a\xc8\xff\x00", 4), 4))));
  ImageFileInfo info;
  const Image image = ReadImage(dir / "ga.png", &info);
  EXPECT_EQ(image.channels, 2);
  EXPECT_EQ(image.pixels, Codes8({10, 200, 255, 0}));  // Never premultiplied.
  EXPECT_EQ(info.channel_names, (std::vector<std::string>{"Y", "A"}));
}

TEST(PngCodec, OneBitGreyWidensToZeroAndOne) {
  // 1011001110, padded to two bytes.
  const Image image = Decode(PngFile(IhdrData(10, 1, 1, 0), StoredZlib(Scanlines("\xb3\x80", 2))));
  EXPECT_EQ(image.pixels, (std::vector<float>{1, 0, 1, 1, 0, 0, 1, 1, 1, 0}));
}

TEST(PngCodec, TrnsAddsAlphaToRgb) {
  const std::string trns = PngChunk("tRNS", std::string("\x00\x01\x00\x02\x00\x03", 6));
  const Image image = Decode(
      PngFile(IhdrData(2, 1, 8, 2), StoredZlib(Scanlines("\x01\x02\x03\x04\x05\x06", 6)), trns));
  EXPECT_EQ(image.pixels, Codes8({1, 2, 3, 0, 4, 5, 6, 255}));
}

// Adam7 (PNG specification, 8.2): each pass's pixels, as rows with their filter bytes; a pass
// with no pixels is left out.
std::string Adam7Scanlines(const std::string& pixels, int width, int height) {
  const int x0[7] = {0, 4, 0, 2, 0, 1, 0}, y0[7] = {0, 0, 4, 0, 2, 0, 1};
  const int dx[7] = {8, 8, 4, 4, 2, 2, 1}, dy[7] = {8, 8, 8, 4, 4, 2, 2};
  std::string raw;
  for (int pass = 0; pass < 7; ++pass) {
    for (int y = y0[pass]; y < height; y += dy[pass]) {
      std::string row;
      for (int x = x0[pass]; x < width; x += dx[pass])
        row += pixels[y * width + x];
      if (!row.empty()) raw += '\0' + row;
    }
  }
  return raw;
}

TEST(PngCodec, InterlacedDecodesLikeProgressive) {
  std::string pixels;
  std::vector<int> codes;
  for (int i = 0; i < 9 * 6; ++i) {
    pixels += static_cast<char>(4 * i + 1);
    codes.push_back(4 * i + 1);
  }
  const Image interlaced =
      Decode(PngFile(IhdrData(9, 6, 8, 0, true), StoredZlib(Adam7Scanlines(pixels, 9, 6))));
  EXPECT_EQ(interlaced.width, 9);
  EXPECT_EQ(interlaced.height, 6);
  EXPECT_EQ(interlaced.pixels, Codes8(codes));
}

// ReadImageSize reads the signature and IHDR only: a file whose pixels are corrupt, or that ends
// after its IHDR, still gives its size; one cut inside IHDR is an error naming the file.
TEST(PngCodec, SizeComesFromTheHeaderAlone) {
  testing::TempDir dir;
  const std::string bad = testing::CorruptZlibPng(7, 5);
  WriteBytes(dir / "badz.png", bad);
  int width = 0, height = 0;
  ReadImageSize(dir / "badz.png", &width, &height);
  EXPECT_EQ(width, 7);
  EXPECT_EQ(height, 5);
  WriteBytes(dir / "head.png", bad.substr(0, kPngHeaderBytes));
  ReadImageSize(dir / "head.png", &width, &height);
  EXPECT_EQ(width, 7);
  WriteBytes(dir / "cut.png", bad.substr(0, 20));
  EXPECT_EQ(ErrorOf([&] { ReadImageSize(dir / "cut.png", &width, &height); }),
            (dir / "cut.png").string() +
                ": corrupt or truncated image: PNG chunk IHDR at byte 8 needs 25 bytes, the file "
                "has 12 left (truncated file)");
  std::string bad_crc = bad;
  bad_crc[17] ^= 0x01;  // Width, IHDR's CRC unchanged.
  WriteBytes(dir / "crc.png", bad_crc);
  EXPECT_EQ(ErrorOf([&] { ReadImageSize(dir / "crc.png", &width, &height); }),
            (dir / "crc.png").string() +
                ": corrupt or truncated image: PNG chunk IHDR at byte 8 fails its CRC check");
}

TEST(PngCodec, HeaderGivesTheColourTypesChannels) {
  const auto header = [](int bits, int color_type) {
    const std::string png = PngFile(IhdrData(3, 2, bits, color_type), "");
    return PngHeaderInfo(reinterpret_cast<const unsigned char*>(png.data()), png.size(), "h.png");
  };
  EXPECT_EQ(header(1, 0).channels, 1);
  EXPECT_EQ(header(16, 0).bits_per_channel, 16);
  EXPECT_EQ(header(8, 2).channels, 3);
  EXPECT_EQ(header(4, 3).channels, 3);
  EXPECT_EQ(header(4, 3).bits_per_channel, 8);
  EXPECT_EQ(header(16, 4).channels, 2);
  EXPECT_EQ(header(8, 6).channels, 4);
  EXPECT_EQ(header(8, 6).width, 3);
  EXPECT_EQ(header(8, 6).height, 2);
  EXPECT_EQ(ErrorOf([&] { header(16, 3); }),
            "h.png: corrupt or truncated image: PNG header gives bit depth 16 for colour type 3, "
            "which PNG does not allow");
  EXPECT_EQ(ErrorOf([&] {
              const std::string png = PngFile(IhdrData(0, 2, 8, 0), "");
              PngHeaderInfo(reinterpret_cast<const unsigned char*>(png.data()), png.size(), "z");
            }),
            "z: corrupt or truncated image: PNG header gives an invalid size of 0x2 pixels");
}

}  // namespace
}  // namespace codedvo
