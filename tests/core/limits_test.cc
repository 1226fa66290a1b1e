// Size limits checked before allocating (core/limits.h), one-line messages (OneLine), the .npy
// shape checks and the PNG damage that libpng reports through our handlers, as one line.
#include "core/limits.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "core/image_io.h"
#include "core/npy.h"
#include "core/png_codec.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

using testing::ErrorOf;

void WriteRawNpy(const std::filesystem::path& path, const std::string& shape, size_t bytes,
                 const std::string& descr = "<f4") {
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (" + shape + "), }\n";
  std::string file = std::string("\x93NUMPY\x01\x00", 8);
  file.push_back(static_cast<char>(header.size() & 0xff));
  file.push_back(static_cast<char>(header.size() >> 8));
  std::ofstream(path, std::ios::binary) << file << header << std::string(bytes, '\0');
}

TEST(Limits, ImageSizesAreCheckedAgainstTheDocumentedLimits) {
  EXPECT_EQ(ErrorOf([] { CheckImageSize("a.png", "the image", 640, 480, 3); }), "");
  EXPECT_EQ(ErrorOf([] { CheckImageSize("a.png", "the image", 100000, 100000, 3); }),
            "a.png: the image is 100000x100000 pixels, above the limit of 65536 pixels per side");
  EXPECT_EQ(ErrorOf([] { CheckImageSize("a.png", "the image", 16384, 16384, 1); }),
            "a.png: the image is 16384x16384 pixels, above the limit of 134217728 pixels per "
            "image");
  EXPECT_EQ(ErrorOf([] { CheckImageSize("a.exr", "the image", 16384, 8192, 5); }),
            "a.exr: the image is 16384x8192 pixels x 5 channels, above the limit of 536870912 "
            "values per image");
  EXPECT_EQ(ErrorOf([] { CheckImageSize("a.npy", "the array", 0, 0, 1); }),
            "a.npy: the array is 0x0 pixels, empty");
}

TEST(Limits, MemoryNeedsAreComparedWithWhatTheMachineHas) {
  EXPECT_EQ(ByteText(512), "512 bytes");
  EXPECT_EQ(ByteText(3ull << 29), "1.5 GiB");
  EXPECT_EQ(ErrorOf([] { CheckMemoryNeed("render: x", 3ull << 30, 2ull << 30); }),
            "render: x needs about 3.0 GiB of memory, more than the 2.0 GiB this machine has");
  EXPECT_EQ(ErrorOf([] { CheckMemoryNeed("render: x", 1ull << 30, 2ull << 30); }), "");
  EXPECT_EQ(ErrorOf([] { CheckMemoryNeed("render: x", 1ull << 40, 0); }), "");  // Unknown.
  EXPECT_GT(PhysicalMemoryBytes(), 1ull << 26);
}

TEST(Limits, OneLineFoldsThirdPartyLineBreaks) {
  EXPECT_EQ(OneLine("Read error: hit end of file\nPNG read error: IDAT\n  PNG library error\n"),
            "Read error: hit end of file; PNG read error: IDAT; PNG library error");
  EXPECT_EQ(OneLine("  plain  "), "plain");
  EXPECT_EQ(OneLine("\n\n"), "");
}

TEST(Limits, ErrorMessagesAreAlwaysOneLine) {
  EXPECT_STREQ(Error("a\nb\tc\x01").what(), "a\\nb\\tc\\x01");
  EXPECT_EQ(ErrorOf([] { ThrowFileError("x\ny.npy", "bad"); }), "x\\ny.npy: bad");
}

TEST(Npy, QuotedHeaderTextStaysOnOneLine) {
  // make fuzz found this: a dtype with a newline in it made a two-line message.
  testing::TempDir dir;
  WriteRawNpy(dir / "dtype.npy", "1, 3", 12, "__\n__");
  EXPECT_EQ(ErrorOf([&] { ReadNpy(dir / "dtype.npy"); }),
            (dir / "dtype.npy").string() +
                ": dtype '__\\n__' is not supported (need little-endian float32)");
  WriteRawNpy(dir / "shape.npy", "1,\n-3", 12);
  EXPECT_EQ(ErrorOf([&] { ReadNpy(dir / "shape.npy"); }),
            (dir / "shape.npy").string() + ": npy header has a bad shape '1,\\n-3'");
}

TEST(Npy, ShapesAreCheckedBeforeAllocating) {
  testing::TempDir dir;
  WriteRawNpy(dir / "overflow.npy", "4294967296, 4294967296, 3", 64);
  EXPECT_EQ(ErrorOf([&] { ReadNpy(dir / "overflow.npy"); }),
            (dir / "overflow.npy").string() +
                ": npy shape 4294967296x4294967296x3 has more than the limit of 536870912 values");
  // "-64" must not wrap to 2^64 - 64 (whose product with -48 is 3072, the data's size).
  WriteRawNpy(dir / "negative.npy", "-64, -48", 3072 * 4);
  EXPECT_EQ(ErrorOf([&] { ReadNpy(dir / "negative.npy"); }),
            (dir / "negative.npy").string() + ": npy header has a bad shape '-64, -48'");
  WriteRawNpy(dir / "empty.npy", "0, 0", 0);
  const NpyArray empty = ReadNpy(dir / "empty.npy");  // No memcpy from a null pointer.
  EXPECT_EQ(empty.shape, (std::vector<size_t>{0, 0}));
  EXPECT_TRUE(empty.values.empty());
  EXPECT_EQ(ErrorOf([&] { ReadImage(dir / "empty.npy"); }),
            (dir / "empty.npy").string() + ": the array is 0x0 pixels, empty");
}

// The damage the former chunk-by-chunk check caught before decoding, now found while decoding
// (core/png_codec.h), each as one message.
TEST(PngStructure, TruncatedAndCorruptChunksAreErrors) {
  testing::TempDir dir;
  WriteImage(dir / "a.png", Image(8, 8, 3, 0.5f));
  std::string bytes;
  {
    std::ifstream in(dir / "a.png", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const auto problem = [](const std::string& b) {
    return ErrorOf(
        [&] { DecodePng(reinterpret_cast<const unsigned char*>(b.data()), b.size(), "a.png"); });
  };
  EXPECT_EQ(problem(bytes), "");
  EXPECT_EQ(problem("GIF89a"), "a.png: corrupt or truncated image: not a PNG file (bad signature)");
  EXPECT_NE(problem(bytes.substr(0, 60)).find("(truncated file)"), std::string::npos)
      << problem(bytes.substr(0, 60));
  std::string flipped = bytes;
  flipped[40] ^= 0x10;  // Inside the chunk after IHDR.
  EXPECT_NE(problem(flipped).find(": CRC error"), std::string::npos) << problem(flipped);
  EXPECT_NE(problem(bytes.substr(0, bytes.size() - 12)).find("without an IEND"), std::string::npos);
  // The check of the standard test vector: CRC-32("123456789") = 0xCBF43926.
  EXPECT_EQ(Crc32(reinterpret_cast<const unsigned char*>("123456789"), 9), 0xCBF43926u);
  std::ofstream(dir / "cut.png", std::ios::binary) << bytes.substr(0, 60);
  const std::string e = ErrorOf([&] { ReadImage(dir / "cut.png"); });
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_NE(e.find("cut.png: corrupt or truncated image: PNG "), std::string::npos) << e;
  EXPECT_NE(e.find("(truncated file)"), std::string::npos) << e;
}

}  // namespace
}  // namespace codedvo
