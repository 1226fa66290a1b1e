// CheckExrHeader (core/exr_header.h): EXR files whose headers claim more than they hold are
// refused before OpenEXR allocates what they claim, and ReadImage goes through the check.
#include "core/exr_header.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

void WriteBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

void PutLittle32(uint32_t v, std::string* bytes, size_t at) {
  for (int i = 0; i < 4; ++i)
    (*bytes)[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

// A 4 x 3 RGB EXR with a string attribute "note", as bytes.
std::string SmallExr(const fs::path& dir) {
  ImageWriteOptions options;
  options.string_attributes["note"] = "hello";
  WriteImage(dir / "small.exr", Image(4, 3, 3, 0.25f), options);
  return ReadTextFile(dir / "small.exr");
}

// Offset of the value of attribute name of the given type (after its 4-byte size).
size_t ValueOffset(const std::string& bytes, const std::string& name, const std::string& type) {
  const std::string key = name + std::string(1, '\0') + type + std::string(1, '\0');
  const size_t at = bytes.find(key);
  EXPECT_NE(at, std::string::npos) << name;
  return at + key.size() + 4;
}

TEST(ExrHeader, AcceptsTheFilesWeWrite) {
  testing::TempDir dir;
  SmallExr(dir.path());
  EXPECT_EQ(ErrorOf([&] { CheckExrHeader(dir / "small.exr"); }), "");
  EXPECT_EQ(ReadImage(dir / "small.exr").pixels, std::vector<float>(36, 0.25f));
}

TEST(ExrHeader, RefusesAnAttributeThatClaimsMoreThanTheFile) {
  testing::TempDir dir;
  std::string bytes = SmallExr(dir.path());
  PutLittle32(0x7fffffff, &bytes, ValueOffset(bytes, "note", "string") - 4);
  WriteBytes(dir / "claim.exr", bytes);
  const std::string expected = (dir / "claim.exr").string() +
                               ": EXR attribute 'note' claims 2147483647 bytes, the file has ";
  EXPECT_EQ(ErrorOf([&] { CheckExrHeader(dir / "claim.exr"); }).rfind(expected, 0), 0u);
  // ReadImage and ReadImageSize refuse it the same way, before OpenEXR sees it.
  EXPECT_EQ(ErrorOf([&] { ReadImage(dir / "claim.exr"); }).rfind(expected, 0), 0u);
  int width = 0, height = 0;
  EXPECT_EQ(ErrorOf([&] { ReadImageSize(dir / "claim.exr", &width, &height); }).rfind(expected, 0),
            0u);
}

TEST(ExrHeader, RefusesADataWindowAboveTheLimits) {
  testing::TempDir dir;
  std::string bytes = SmallExr(dir.path());
  PutLittle32(99999, &bytes, ValueOffset(bytes, "dataWindow", "box2i") + 8);  // x_max
  WriteBytes(dir / "wide.exr", bytes);
  EXPECT_EQ(ErrorOf([&] { ReadImage(dir / "wide.exr"); }),
            (dir / "wide.exr").string() +
                ": EXR part 0's data window is 100000x3 pixels, above the limit of 65536 pixels "
                "per side");
}

TEST(ExrHeader, RefusesUnknownChannelTypes) {
  // make fuzz found this: OpenImageIO 2.4 aborts on a channel of pixel type 3.
  testing::TempDir dir;
  std::string bytes = SmallExr(dir.path());
  const size_t list = ValueOffset(bytes, "channels", "chlist");
  PutLittle32(3, &bytes, bytes.find(std::string("G\0", 2), list) + 2);
  WriteBytes(dir / "type.exr", bytes);
  EXPECT_EQ(
      ErrorOf([&] { ReadImage(dir / "type.exr"); }),
      (dir / "type.exr").string() + ": EXR channel 'G' has pixel type 3 (not uint, half or float)");
}

TEST(ExrHeader, RefusesFixedSizeAttributesOfAnotherSize) {
  // make fuzz found this: OpenEXR reads a box2i as 16 bytes whatever its size says, then reads
  // the rest of the header from there (a string attribute of 2 GiB, in that case).
  testing::TempDir dir;
  std::string bytes = SmallExr(dir.path());
  PutLittle32(20, &bytes, ValueOffset(bytes, "dataWindow", "box2i") - 4);
  WriteBytes(dir / "box.exr", bytes);
  EXPECT_EQ(ErrorOf([&] { ReadImage(dir / "box.exr"); }),
            (dir / "box.exr").string() +
                ": EXR attribute 'dataWindow' of type box2i has 20 bytes, not 16 (corrupt file)");
  bytes = SmallExr(dir.path());
  const size_t list = ValueOffset(bytes, "channels", "chlist");
  PutLittle32(static_cast<uint32_t>(bytes.find(std::string("compression\0", 12), list) - list + 1),
              &bytes, list - 4);
  WriteBytes(dir / "list.exr", bytes);
  EXPECT_EQ(ErrorOf([&] { ReadImage(dir / "list.exr"); }),
            (dir / "list.exr").string() +
                ": EXR channel list ends before its attribute does (corrupt file)");
}

TEST(ExrHeader, RefusesOffsetTablesLargerThanTheFile) {
  testing::TempDir dir;
  std::string bytes = SmallExr(dir.path());
  // 4 x 60001 is within the limits, but its offset table alone needs more bytes than the file.
  PutLittle32(60000, &bytes, ValueOffset(bytes, "dataWindow", "box2i") + 12);  // y_max
  WriteBytes(dir / "tall.exr", bytes);
  const std::string message = ErrorOf([&] { CheckExrHeader(dir / "tall.exr"); });
  EXPECT_EQ(message.rfind((dir / "tall.exr").string() + ": EXR offset tables need ", 0), 0u)
      << message;
  EXPECT_NE(message.find("(truncated or corrupt file)"), std::string::npos) << message;
}

TEST(ExrHeader, RefusesTruncatedHeadersAndOtherFiles) {
  testing::TempDir dir;
  const std::string bytes = SmallExr(dir.path());
  WriteBytes(dir / "cut.exr", bytes.substr(0, 40));
  EXPECT_EQ(
      ErrorOf([&] {
        CheckExrHeader(dir / "cut.exr");
      }).rfind((dir / "cut.exr").string() + ": EXR header is truncated: it needs bytes up to ", 0),
      0u);
  WriteBytes(dir / "png.exr", "\x89PNG\r\n\x1a\n");
  EXPECT_EQ(ErrorOf([&] { CheckExrHeader(dir / "png.exr"); }),
            (dir / "png.exr").string() + ": not a readable OpenEXR file (bad magic number)");
  EXPECT_EQ(ErrorOf([&] { CheckExrHeader(dir / "none.exr"); }),
            (dir / "none.exr").string() + ": file not found");
}

}  // namespace
}  // namespace codedvo
