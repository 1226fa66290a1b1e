// PSF bank files: EXR and .npy round trips, loading the published bank, each validation error,
// and the contact sheet.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "core/error.h"
#include "core/image_io.h"
#include "core/npy.h"
#include "optics/psf.h"
#include "optics/psf_bank_io.h"
#include "tests/core/test_dir.h"
#include "tests/optics/optics_test_util.h"
#include "tests/test_util.h"

namespace codedvo::optics {
namespace {

using testing::ErrorOf;

using testing::ReferencePath;

#define EXPECT_ERROR_HAS(body, text)                     \
  do {                                                   \
    const std::string message = ErrorOf([&] { body; });  \
    EXPECT_NE(message.find(text), std::string::npos)     \
        << "'" << message << "' lacks '" << text << "'"; \
  } while (0)

PsfBank SmallBank() {
  OpticsOptions options;
  options.depths_m = {0.6, 1.3, 4.25};
  options.kernel_size = 9;
  return ComputePsfBank(ReadHeightMap(ReferencePath("phasecam3d/FisherMask_HeightMap.txt"), 23),
                        CircularAperture(23, 1.1), options);
}

TEST(BankExr, RoundTripKeepsValuesDepthsAndParameters) {
  testing::TempDir dir;
  const PsfBank bank = SmallBank();
  WritePsfBankExr(dir / "bank.exr", bank);
  EXPECT_EQ(testing::CountEntries(dir.path()), 1);  // No temporary file left behind.
  const PsfBank back = ReadPsfBank(dir / "bank.exr", {});
  EXPECT_EQ(back.depths_m, bank.depths_m);
  EXPECT_EQ(back.kernel_size, 9);
  EXPECT_EQ(back.values, bank.values);
  EXPECT_EQ(back.wavelengths_m, bank.wavelengths_m);
  EXPECT_EQ(back.parameters, bank.parameters);
  EXPECT_EQ(back.parameters["optics"]["f_number"], 17.0);

  // One part per depth, channels R, G, B float32, the depth in each header.
  auto input = OIIO::ImageInput::open((dir / "bank.exr").string());
  ASSERT_TRUE(input);
  int parts = 0;
  while (input->seek_subimage(parts, 0)) {
    const OIIO::ImageSpec& spec = input->spec();
    EXPECT_EQ(spec.channelnames, (std::vector<std::string>{"R", "G", "B"}));
    EXPECT_EQ(spec.format, OIIO::TypeDesc::FLOAT);
    EXPECT_EQ(spec.find_attribute("codedvo:depth_m")->get<double>(), bank.depths_m[parts]);
    ++parts;
  }
  EXPECT_EQ(parts, 3);
}

TEST(BankNpy, RoundTripAndLayout) {
  testing::TempDir dir;
  const PsfBank bank = SmallBank();
  WritePsfBankNpy(dir / "bank.npy", bank);
  const NpyArray array = ReadNpy(dir / "bank.npy");
  EXPECT_EQ(array.shape, (std::vector<size_t>{3, 9, 9, 3}));
  EXPECT_EQ(array.values, bank.values);
  const PsfBank back = ReadPsfBank(dir / "bank.npy", bank.depths_m);
  EXPECT_EQ(back.values, bank.values);
  EXPECT_EQ(back.depths_m, bank.depths_m);
  WritePsfBank(dir / "again.npy", back);
  EXPECT_EQ(ReadNpy(dir / "again.npy").values, bank.values);
}

TEST(BankNpy, PublishedBankLoads) {
  const OpticsOptions options;
  const PsfBank bank =
      ReadPsfBank(ReferencePath("codedvo/phasecam-psfs-27.npy"), options.DepthsM());
  EXPECT_EQ(bank.DepthCount(), 27);
  EXPECT_EQ(bank.kernel_size, 23);
  for (int d = 0; d < 27; ++d)
    EXPECT_NEAR(bank.Sum(d, 2), 1.0, 1e-4);
  EXPECT_ERROR_HAS(ReadPsfBank(ReferencePath("codedvo/phasecam-psfs-27.npy"), {1, 2}),
                   "27 depth layers but the optics options give 2 depths");
}

// Writes a .npy with an arbitrary header (dtype, shape) and payload.
void WriteRawNpy(const std::filesystem::path& path, const std::string& descr,
                 const std::string& shape, size_t payload_bytes) {
  std::string header =
      "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (" + shape + "), }";
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header.push_back('\n');
  std::string bytes = std::string("\x93NUMPY", 6) + '\x01' + '\x00';
  bytes.push_back(static_cast<char>(header.size() & 0xff));
  bytes.push_back(static_cast<char>(header.size() >> 8));
  bytes += header + std::string(payload_bytes, '\0');
  std::ofstream(path, std::ios::binary) << bytes;
}

TEST(BankValidation, EachBadNpyNamesFileAndProblem) {
  testing::TempDir dir;
  const auto path = [&](const char* name) { return (dir / name).string(); };
  WriteRawNpy(path("int.npy"), "<i4", "2, 3, 3, 3", 2 * 27 * 4);
  EXPECT_ERROR_HAS(ReadPsfBank(path("int.npy"), {1, 2}), path("int.npy"));
  EXPECT_ERROR_HAS(ReadPsfBank(path("int.npy"), {1, 2}), "dtype '<i4'");
  WriteNpy(path("rank3.npy"), {2, 3, 3}, std::vector<float>(18, 0.1f));
  EXPECT_ERROR_HAS(ReadPsfBank(path("rank3.npy"), {1, 2}), "rank-4");
  WriteNpy(path("even.npy"), {1, 4, 4, 3}, std::vector<float>(48, 0.1f));
  EXPECT_ERROR_HAS(ReadPsfBank(path("even.npy"), {1}), "odd and square, found 4 x 4");
  WriteNpy(path("oblong.npy"), {1, 3, 5, 3}, std::vector<float>(45, 0.1f));
  EXPECT_ERROR_HAS(ReadPsfBank(path("oblong.npy"), {1}), "odd and square, found 3 x 5");
  WriteNpy(path("gray.npy"), {1, 3, 3, 1}, std::vector<float>(9, 0.1f));
  EXPECT_ERROR_HAS(ReadPsfBank(path("gray.npy"), {1}), "3 channels (R, G, B), found 1");
  std::vector<float> values(27, 0.1f);
  values[5] = std::nanf("");
  WriteNpy(path("nan.npy"), {1, 3, 3, 3}, values);
  EXPECT_ERROR_HAS(ReadPsfBank(path("nan.npy"), {1}),
                   path("nan.npy") + ": PSF bank value 5 is not finite");
  EXPECT_ERROR_HAS(ReadPsfBank(path("missing.npy"), {1}), "missing.npy: file not found");
  EXPECT_ERROR_HAS(ReadPsfBank(path("bank.txt"), {1}), "unsupported PSF bank extension");
  std::ofstream(path("garbage.npy")) << "not a npy";
  EXPECT_ERROR_HAS(ReadPsfBank(path("garbage.npy"), {1}), "bad magic");
}

TEST(BankValidation, BadExrFiles) {
  testing::TempDir dir;
  const auto path = [&](const char* name) { return (dir / name).string(); };
  // An ordinary RGB EXR is no bank: no depth attribute.
  WriteImage(path("plain.exr"), Image(3, 3, 3, 0.1f));
  EXPECT_ERROR_HAS(ReadPsfBank(path("plain.exr"), {}), "no codedvo:depth_m");
  WriteImage(path("rgba.exr"), Image(3, 3, 4, 0.1f));
  EXPECT_ERROR_HAS(ReadPsfBank(path("rgba.exr"), {}), "has 4 channels");
  WriteImage(path("even.exr"), Image(4, 4, 3, 0.1f));
  EXPECT_ERROR_HAS(ReadPsfBank(path("even.exr"), {}), "odd and square");
  std::ofstream(path("corrupt.exr")) << "not an exr";
  EXPECT_ERROR_HAS(ReadPsfBank(path("corrupt.exr"), {}), path("corrupt.exr"));
  EXPECT_ERROR_HAS(ReadPsfBank(path("missing.exr"), {}), "missing.exr: file not found");
  // Writing refuses an invalid bank and leaves nothing behind.
  PsfBank bad = SmallBank();
  bad.values[3] = INFINITY;
  EXPECT_ERROR_HAS(WritePsfBankExr(path("bad.exr"), bad), "not finite");
  EXPECT_FALSE(std::filesystem::exists(path("bad.exr")));
}

TEST(ContactSheet, TilesNormalisedToTheirOwnMax) {
  testing::TempDir dir;
  const PsfBank bank = SmallBank();
  ContactSheetOptions options;
  options.scale = 3;
  options.gap = 2;
  WritePsfContactSheet(dir / "sheet.png", bank, options);
  const Image sheet = ReadImage(dir / "sheet.png");
  const int pitch = 9 * 3 + 2;
  ASSERT_EQ(sheet.width, 2 + 3 * pitch);
  ASSERT_EQ(sheet.height, 2 + 3 * pitch);
  EXPECT_NEAR(sheet.At(0, 0), 128 / 255.0, 1e-6);  // Grey gap.
  for (int d = 0; d < 3; ++d) {
    for (int c = 0; c < 3; ++c) {
      float peak = 0;
      double sheet_sum = 0, bank_sum = 0;
      for (int y = 0; y < 27; ++y) {
        for (int x = 0; x < 27; ++x) {
          const float v = sheet.At(2 + d * pitch + x, 2 + c * pitch + y);
          peak = std::max(peak, v);
          sheet_sum += v;
        }
      }
      float bank_peak = 0;
      for (int r = 0; r < 9; ++r) {
        for (int col = 0; col < 9; ++col) {
          bank_peak = std::max(bank_peak, bank.At(d, r, col, c));
          bank_sum += bank.At(d, r, col, c);
        }
      }
      EXPECT_EQ(peak, 1.0f) << "tile " << d << ", " << c;
      // 9 pixels per sample, values / peak, rounded to 8 bits.
      EXPECT_NEAR(sheet_sum / 9, bank_sum / bank_peak, 81 * 0.5 / 255);
    }
  }
  EXPECT_EQ(testing::CountEntries(dir.path()), 1);
}

}  // namespace
}  // namespace codedvo::optics
