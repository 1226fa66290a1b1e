// ReadScanlineExr (core/exr_scanline.h), the fast path of ReadImage for the EXRs the project
// writes: the same values and channel order as OpenImageIO's reader, which the other EXRs keep.
#include "core/exr_scanline.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "tests/core/test_dir.h"
#include "tests/test_util.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

// Values with fractions, signs and magnitudes that half rounds, so the order and conversion show.
Image Pattern(int width, int height, int channels) {
  Image image(width, height, channels);
  for (size_t i = 0; i < image.pixels.size(); ++i)
    image.pixels[i] = std::sin(0.37f * static_cast<float>(i)) * (1.0f + static_cast<float>(i % 7));
  return image;
}

// The file as OpenImageIO reads it, as float, and its channel names.
Image ReadWithOiio(const fs::path& path, std::vector<std::string>* names) {
  auto input = OIIO::ImageInput::open(path.string());
  EXPECT_TRUE(input);
  const OIIO::ImageSpec& spec = input->spec();
  Image image(spec.width, spec.height, spec.nchannels);
  EXPECT_TRUE(
      input->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data()));
  *names = spec.channelnames;
  return image;
}

TEST(ExrScanline, ReadsWhatOpenImageIoReadsForEveryChannelSetWeWrite) {
  testing::TempDir dir;
  struct Case {
    const char* name;
    int channels;
    bool half;
    std::vector<std::string> channel_names;
  };
  const std::vector<Case> cases = {{"rgb_half.exr", 3, true, {}},
                                   {"rgb_float.exr", 3, false, {}},
                                   {"rgba_half.exr", 4, true, {}},
                                   {"z.exr", 1, false, {"Z"}},
                                   {"y_half.exr", 1, true, {}}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ImageWriteOptions options;
    options.exr_half = c.half;
    options.channel_names = c.channel_names;
    WriteImage(dir / c.name, Pattern(7, 5, c.channels), options);
    Image fast;
    ImageFileInfo info;
    ASSERT_TRUE(ReadScanlineExr(dir / c.name, &fast, &info));
    std::vector<std::string> names;
    const Image oiio = ReadWithOiio(dir / c.name, &names);
    EXPECT_EQ(fast.width, 7);
    EXPECT_EQ(fast.height, 5);
    EXPECT_EQ(fast.pixels, oiio.pixels);
    EXPECT_EQ(info.channel_names, names);
    EXPECT_EQ(info.bits_per_channel, c.half ? 16 : 32);
    // ReadImage takes the fast path and gives the same.
    ImageFileInfo read_info;
    EXPECT_EQ(ReadImage(dir / c.name, &read_info).pixels, oiio.pixels);
    EXPECT_EQ(read_info.channel_names, names);
  }
}

TEST(ExrScanline, LeavesOtherChannelSetsToOpenImageIo) {
  testing::TempDir dir;
  ImageWriteOptions options;
  options.channel_names = {"R", "G", "B", "Z"};
  WriteImage(dir / "rgbz.exr", Pattern(4, 3, 4), options);
  Image image;
  EXPECT_FALSE(ReadScanlineExr(dir / "rgbz.exr", &image, nullptr));
  EXPECT_TRUE(image.pixels.empty());
  ImageFileInfo info;
  std::vector<std::string> names;
  EXPECT_EQ(ReadImage(dir / "rgbz.exr", &info).pixels,
            ReadWithOiio(dir / "rgbz.exr", &names).pixels);
  EXPECT_EQ(info.channel_names, names);
}

TEST(ExrScanline, TruncatedPixelsAreOneLineNamingTheFile) {
  testing::TempDir dir;
  WriteImage(dir / "full.exr", Pattern(64, 48, 3));
  const std::string bytes = ReadTextFile(dir / "full.exr");
  WriteTextFileAtomically(dir / "cut.exr", bytes.substr(0, bytes.size() - 200));
  const std::string message = ErrorOf([&] { ReadImage(dir / "cut.exr"); });
  EXPECT_EQ(message.rfind((dir / "cut.exr").string() + ": corrupt or truncated image: ", 0), 0u)
      << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

}  // namespace
}  // namespace codedvo
