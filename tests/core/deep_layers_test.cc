// Deep layer files (core/deep_layers.h): round trip, OpenEXR's deep convention (flattening),
// compatibility with OpenEXR's and OpenImageIO's tools, and one-line errors for bad files, some
// written here through OpenEXR directly to bypass the writer's checks.
#include "core/deep_layers.h"

#include <gtest/gtest.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfStringAttribute.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image_io.h"
#include "tests/core/test_dir.h"

namespace codedvo {
namespace {

namespace fs = std::filesystem;

// 3 x 2 pixels, layers at 1, 2, 4 m: pixel 0 has two samples (a 0.25 / 0.75 split), pixel 1
// none, pixel 4 three, the others one.
DeepLayers Example() {
  DeepLayers l;
  l.width = 3;
  l.height = 2;
  l.layer_depths_m = {1.0, 2.0, 4.0};
  l.guard_px = 0;
  const std::vector<std::vector<uint32_t>> layers = {{0, 2}, {}, {1}, {2}, {0, 1, 2}, {1}};
  const std::vector<std::vector<float>> alphas = {{0.25f, 1}, {}, {1}, {1}, {0.5f, 0.5f, 1}, {1}};
  l.sample_offsets = {0};
  for (size_t p = 0; p < layers.size(); ++p) {
    for (size_t i = 0; i < layers[p].size(); ++i) {
      l.layer.push_back(layers[p][i]);
      l.depth_m.push_back(static_cast<float>(l.layer_depths_m[layers[p][i]]));
      l.alpha.push_back(alphas[p][i]);
      for (int c = 0; c < 3; ++c)  // Premultiplied by A; 0.1 steps are not exact in half.
        l.rgb.push_back(alphas[p][i] * (0.1f * (p + 1) + 0.3f * c + 0.01f * i));
    }
    l.sample_offsets.push_back(static_cast<uint32_t>(l.layer.size()));
  }
  return l;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// Writes l through OpenEXR with FLOAT colour, without the writer's checks; channels not in
// `channels` and the attributes not asked for are left out.
void WriteRaw(const fs::path& path, const DeepLayers& l,
              const std::vector<std::string>& channels = {"Z", "A", "R", "G", "B", "layer"},
              bool attributes = true) {
  Imf::Header header(l.width, l.height);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = Imf::ZIPS_COMPRESSION;
  if (attributes) {
    header.insert("codedvo:layer_depths_m", Imf::StringAttribute("[1, 2, 4]"));
    header.insert("codedvo:guard_px", Imf::FloatAttribute(0));
  }
  std::vector<uint32_t> counts(l.PixelCount());
  for (size_t p = 0; p < counts.size(); ++p)
    counts[p] = l.sample_offsets[p + 1] - l.sample_offsets[p];
  Imf::DeepFrameBuffer buffer;
  buffer.insertSampleCountSlice(
      Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()), 4, 4 * l.width));
  std::vector<std::vector<char*>> pointers;
  DeepLayers& m = const_cast<DeepLayers&>(l);
  for (const std::string& name : channels) {
    char* base = name == "Z"       ? reinterpret_cast<char*>(m.depth_m.data())
                 : name == "A"     ? reinterpret_cast<char*>(m.alpha.data())
                 : name == "layer" ? reinterpret_cast<char*>(m.layer.data())
                                   : reinterpret_cast<char*>(m.rgb.data() + (name == "R"   ? 0
                                                                             : name == "G" ? 1
                                                                                           : 2));
    const size_t stride = name == "R" || name == "G" || name == "B" ? 12 : 4;
    const Imf::PixelType type = name == "layer" ? Imf::UINT : Imf::FLOAT;
    header.channels().insert(name, Imf::Channel(type));
    pointers.emplace_back(l.PixelCount());
    for (size_t p = 0; p < l.PixelCount(); ++p)
      pointers.back()[p] = base + stride * l.sample_offsets[p];
    buffer.insert(name, Imf::DeepSlice(type, reinterpret_cast<char*>(pointers.back().data()),
                                       sizeof(char*), sizeof(char*) * l.width, stride));
  }
  Imf::DeepScanLineOutputFile file(path.c_str(), header);
  file.setFrameBuffer(buffer);
  file.writePixels(l.height);
}

TEST(DeepLayers, RoundTripKeepsSamplesAndHeader) {
  testing::TempDir dir;
  DeepLayers l = Example();
  l.guard_px = 0;
  WriteDeepLayers(dir / "a.exr", l);
  const DeepLayers back = ReadDeepLayers(dir / "a.exr");
  EXPECT_EQ(back.width, 3);
  EXPECT_EQ(back.height, 2);
  EXPECT_EQ(back.layer_depths_m, l.layer_depths_m);
  EXPECT_EQ(back.guard_px, 0);
  EXPECT_EQ(back.sample_offsets, l.sample_offsets);
  EXPECT_EQ(back.layer, l.layer);
  EXPECT_EQ(back.depth_m, l.depth_m);  // FLOAT: exact.
  EXPECT_EQ(back.alpha, l.alpha);      // FLOAT: exact.
  ASSERT_EQ(back.rgb.size(), l.rgb.size());
  bool rounded = false;
  for (size_t i = 0; i < l.rgb.size(); ++i) {
    EXPECT_NEAR(back.rgb[i], l.rgb[i], l.rgb[i] * 4.9e-4f) << i;  // HALF: 2^-11 relative.
    rounded |= back.rgb[i] != l.rgb[i];
  }
  EXPECT_TRUE(rounded);
  const DeepLayers header = ReadDeepLayersHeader(dir / "a.exr");
  EXPECT_EQ(header.width, 3);
  EXPECT_TRUE(header.layer.empty());
  // Beyond half's range the colour channels are FLOAT, and exact.
  l.rgb[0] = 1e5f;
  l.rgb[1] = 1.0f / 3.0f;
  WriteDeepLayers(dir / "b.exr", l);
  EXPECT_EQ(ReadDeepLayers(dir / "b.exr").rgb, l.rgb);
  // The same layers give the same bytes (no timestamps).
  WriteDeepLayers(dir / "c.exr", l);
  EXPECT_EQ(ReadTextFile(dir / "b.exr"), ReadTextFile(dir / "c.exr"));
}

// OpenEXR's "over": pixel 0 = C_0 + (1 - 0.25) C_1; its shares are 0.25 and 0.75.
TEST(DeepLayers, FlatteningFollowsOpenExrsDeepConvention) {
  const DeepLayers l = Example();
  const std::vector<float> t = SampleTransmittance(l);
  EXPECT_FLOAT_EQ(t[0], 1.0f);
  EXPECT_FLOAT_EQ(t[1], 0.75f);
  EXPECT_FLOAT_EQ(t[4] * l.alpha[4] + t[5] * l.alpha[5] + t[6] * l.alpha[6], 1.0f);
  EXPECT_FLOAT_EQ(t[5] * l.alpha[5], 0.25f);  // Pixel 4: 0.5, then half of the rest, then 0.25.
  const Image flat = FlattenDeepLayers(l);
  EXPECT_FLOAT_EQ(flat.At(0, 0, 1), l.rgb[1] + 0.75f * l.rgb[4]);
  EXPECT_FLOAT_EQ(flat.At(1, 0, 0), 0.0f);  // No samples: nothing.
  EXPECT_FLOAT_EQ(flat.At(2, 0, 2), l.rgb[3 * 2 + 2]);
}

TEST(DeepLayers, BadFilesGiveOneLineErrorsNamingTheFile) {
  testing::TempDir dir;
  const auto expect = [&](const fs::path& path, const std::string& what) {
    const std::string message = ErrorOf([&] { ReadDeepLayers(path); });
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(what), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  };
  WriteRaw(dir / "good.exr", Example());
  EXPECT_EQ(ReadDeepLayers(dir / "good.exr").layer, Example().layer);
  WriteRaw(dir / "no_layer.exr", Example(), {"Z", "A", "R", "G", "B"});
  expect(dir / "no_layer.exr", "no channel 'layer'");
  WriteRaw(dir / "no_attr.exr", Example(), {"Z", "A", "R", "G", "B", "layer"}, false);
  expect(dir / "no_attr.exr", "no header attribute codedvo:layer_depths_m");
  DeepLayers bad = Example();
  bad.layer[3] = 3;  // Beyond the 3 layer depths.
  WriteRaw(dir / "layer.exr", bad);
  expect(dir / "layer.exr", "pixel (0, 1) sample 0: layer 3 but the file has 3 layer depths");
  for (float a : {1.5f, 0.0f, -0.1f, std::numeric_limits<float>::quiet_NaN()}) {
    bad = Example();
    bad.alpha[0] = a;
    WriteRaw(dir / "alpha.exr", bad);
    expect(dir / "alpha.exr", "pixel (0, 0) sample 0: coverage A = ");
  }
  bad = Example();
  bad.rgb[3 * 5 + 1] = std::numeric_limits<float>::infinity();
  WriteRaw(dir / "rgb.exr", bad);
  expect(dir / "rgb.exr", "pixel (1, 1) sample 1: radiance G is not finite");
  bad = Example();
  bad.depth_m[2] = std::numeric_limits<float>::quiet_NaN();
  WriteRaw(dir / "z.exr", bad);
  expect(dir / "z.exr", "pixel (2, 0) sample 0: depth Z = ");
  bad = Example();
  std::swap(bad.layer[4], bad.layer[5]);  // Pixel 4: layers 1, 0, 2.
  WriteRaw(dir / "order.exr", bad);
  expect(dir / "order.exr", "pixel (1, 1) sample 1: samples are not sorted near to far");
  // A dense (flat) EXR such as the old A.k/R.k/G.k/B.k stacks, a non-EXR and a missing file.
  WriteImage(dir / "dense.exr", Image(3, 2, 4, 0.5f));
  expect(dir / "dense.exr", "is not a deep scanline OpenEXR image");
  WriteTextFileAtomically(dir / "text.exr", "not an image");
  expect(dir / "text.exr", "not a readable OpenEXR file");
  expect(dir / "missing.exr", "file not found");
  // The writer refuses what the reader would.
  bad = Example();
  bad.alpha[2] = 2.0f;
  EXPECT_NE(ErrorOf([&] { WriteDeepLayers(dir / "w.exr", bad); }).find("w.exr: pixel (2, 0)"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "w.exr"));
}

// OpenEXR's exrheader and OpenImageIO's oiiotool read the file (skipped where not installed:
// `apt-get install openexr`, `scripts/setup bench` installs oiiotool).
TEST(DeepLayers, OpenExrAndOpenImageIoToolsReadTheFile) {
  testing::TempDir dir;
  WriteDeepLayers(dir / "a.exr", Example());
  int found = 0;
  for (const std::string tool : {"exrheader", "oiiotool --info -v"}) {
    const std::string name = tool.substr(0, tool.find(' '));
    if (std::system(("command -v " + name + " > /dev/null 2>&1").c_str()) != 0) continue;
    ++found;
    const fs::path log = dir / (name + ".log");
    ASSERT_EQ(std::system(
                  (tool + " " + (dir / "a.exr").string() + " > " + log.string() + " 2>&1").c_str()),
              0)
        << ReadTextFile(log);
    const std::string text = ReadTextFile(log);
    EXPECT_NE(text.find("deep"), std::string::npos) << text;
    EXPECT_NE(text.find("codedvo:layer_depths_m"), std::string::npos) << text;
    EXPECT_NE(text.find("layer"), std::string::npos) << text;
  }
  if (found == 0) GTEST_SKIP() << "neither exrheader nor oiiotool is installed";
}

}  // namespace
}  // namespace codedvo
