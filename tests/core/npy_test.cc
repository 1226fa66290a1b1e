#include "core/npy.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

TEST(Npy, RoundTripsShapeAndValues) {
  testing::TempDir dir;
  const std::vector<float> values = {0.5f, -1.25f, 3.0f, 1e-7f, 42.0f, 0.0f};
  WriteNpy(dir / "a.npy", {2, 3}, values);
  const NpyArray array = ReadNpy(dir / "a.npy");
  EXPECT_EQ(array.shape, (std::vector<size_t>{2, 3}));
  EXPECT_EQ(array.values, values);
}

TEST(Npy, ReadsThePublishedCodedvoBank) {
  const NpyArray bank = ReadNpy(CODEDVO_SHARED_DIR "/reference/codedvo/phasecam-psfs-27.npy");
  ASSERT_EQ(bank.shape, (std::vector<size_t>{27, 23, 23, 3}));
  // The README says the B channel of every layer sums to 1.
  double blue_sum = 0;
  for (size_t i = 0; i < 23 * 23; ++i)
    blue_sum += bank.values[i * 3 + 2];
  EXPECT_NEAR(blue_sum, 1.0, 1e-4);
}

TEST(Npy, RejectsBadMagicAndTruncation) {
  testing::TempDir dir;
  {
    std::ofstream out(dir / "bad.npy");
    out << "not numpy at all";
  }
  EXPECT_THROW(ReadNpy(dir / "bad.npy"), Error);
  WriteNpy(dir / "ok.npy", {4, 4}, std::vector<float>(16, 1.0f));
  std::filesystem::resize_file(dir / "ok.npy", std::filesystem::file_size(dir / "ok.npy") - 8);
  try {
    ReadNpy(dir / "ok.npy");
    FAIL() << "truncated file accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("ok.npy"), std::string::npos) << e.what();
  }
}

// A shape with a 0 (found by fuzz_npy) passed a null pointer to memcpy (UBSan under make
// test-sanitize); it reads as an empty array.
TEST(Npy, EmptyArrayReadsWithItsShape) {
  testing::TempDir dir;
  const std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (0, 3, 3, 3), }";
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8) + '\x76' + '\x00' + header;
  bytes += std::string(10 + 118 - bytes.size() - 1, ' ') + '\n';
  bytes += std::string(12, '\x3e');
  std::ofstream(dir / "empty.npy", std::ios::binary) << bytes;
  const NpyArray array = ReadNpy(dir / "empty.npy");
  EXPECT_EQ(array.shape, (std::vector<size_t>{0, 3, 3, 3}));
  EXPECT_TRUE(array.values.empty());
}

// A negative dimension (std::stoul wraps it) or a shape whose product overflows threw
// std::length_error from vector::resize (found by fuzz_npy); now both are errors naming the file.
TEST(Npy, NegativeAndOverflowingShapesAreErrors) {
  testing::TempDir dir;
  for (const std::string shape : {"(-2, 3)", "(4294967296, 4294967297)", "(99999999999, 3)"}) {
    const std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape + ", }";
    std::string bytes = std::string("\x93NUMPY\x01\x00", 8) + '\x76' + '\x00' + header;
    bytes += std::string(10 + 118 - bytes.size() - 1, ' ') + '\n' + std::string(24, '\0');
    std::ofstream(dir / "bad.npy", std::ios::binary) << bytes;
    const std::string error = testing::ErrorOf([&] { ReadNpy(dir / "bad.npy"); });
    EXPECT_EQ(error.rfind((dir / "bad.npy").string() + ": ", 0), 0u) << shape << ": " << error;
  }
}

TEST(Npy, RejectsOtherDtypes) {
  testing::TempDir dir;
  std::string header = "{'descr': '<i4', 'fortran_order': False, 'shape': (2,), }";
  header.append(128 - 10 - header.size() - 1, ' ');
  header.push_back('\n');
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes.push_back(static_cast<char>(header.size()));
  bytes.push_back(0);
  bytes += header + std::string(8, '\0');
  {
    std::ofstream out(dir / "int.npy", std::ios::binary);
    out << bytes;
  }
  try {
    ReadNpy(dir / "int.npy");
    FAIL() << "int32 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("<i4"), std::string::npos) << e.what();
  }
}

// Writes a version 1.0 .npy with the given header dict and data bytes.
void WriteWithHeader(const std::filesystem::path& path, std::string header,
                     const std::string& data) {
  header.append(128 - 10 - header.size() - 1, ' ');
  header.push_back('\n');
  std::string bytes = std::string("\x93NUMPY\x01\x00", 8);
  bytes.push_back(static_cast<char>(header.size()));
  bytes.push_back(0);
  std::ofstream(path, std::ios::binary) << bytes << header << data;
}

TEST(Npy, ReadsTheHeaderDictAsPythonWritesIt) {
  testing::TempDir dir;
  const std::string two_floats("\0\0\x80\x3f\0\0\0\x40", 8);  // 1.0f, 2.0f
  // Whitespace around the colons, keys in another order, a key that only looks like one.
  WriteWithHeader(dir / "spaced.npy",
                  "{'shape' :\t(2,) , 'x_descr': 'nope', 'fortran_order' : False, 'descr' : '<f4'}",
                  two_floats);
  const NpyArray array = ReadNpy(dir / "spaced.npy");
  EXPECT_EQ(array.shape, (std::vector<size_t>{2}));
  EXPECT_EQ(array.values, (std::vector<float>{1.0f, 2.0f}));
  WriteWithHeader(dir / "fortran.npy", "{'descr': '<f4', 'fortran_order': True, 'shape': (2,), }",
                  two_floats);
  EXPECT_EQ(testing::ErrorOf([&] { ReadNpy(dir / "fortran.npy"); }),
            (dir / "fortran.npy").string() +
                ": Fortran-order arrays are not supported (save with C order)");
  WriteWithHeader(dir / "noshape.npy", "{'descr': '<f4', 'fortran_order': False, 'shape': 2}",
                  two_floats);
  EXPECT_EQ(testing::ErrorOf([&] { ReadNpy(dir / "noshape.npy"); }),
            (dir / "noshape.npy").string() + ": npy header has no shape");
  WriteWithHeader(dir / "nodtype.npy", "{'fortran_order': False, 'shape': (2,)}", two_floats);
  EXPECT_EQ(testing::ErrorOf([&] { ReadNpy(dir / "nodtype.npy"); }),
            (dir / "nodtype.npy").string() + ": npy header has no dtype");
}

}  // namespace
}  // namespace codedvo
