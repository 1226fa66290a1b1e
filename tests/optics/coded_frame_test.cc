// File-level coding: colour linearisation and rounding, deep layer stacks, size checks; sensor
// noise determinism and statistics.
#include "optics/coded_frame.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include "core/deep_layers.h"
#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "optics/coded_image_direct.h"
#include "optics/sensor_noise.h"
#include "tests/core/test_dir.h"
#include "tests/optics/coded_test_util.h"
#include "tests/test_util.h"

namespace codedvo::optics {
namespace {

// A fraction kStay of the light stays, the rest moves one pixel right: on a 0/1 column pattern
// the odd columns become kStay.
constexpr double kStay = 76.8 / 255.0;

PsfBank TwoTapBank() {
  return testing::MakeBank({1.0, 2.0}, 3, [](int, int row, int col, int) {
    return row != 1 || col == 0 ? 0.0 : (col == 1 ? kStay : 1.0 - kStay);
  });
}

void WriteColumns(const std::filesystem::path& rgb, const std::filesystem::path& depth) {
  Image image(8, 4, 3);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x)
      for (int c = 0; c < 3; ++c)
        image.At(x, y, c) = x % 2 ? 1.0f : 0.0f;
  WriteImage(rgb, image);
  WriteDepth(depth, Image(8, 4, 1, 1.5f), 5000);
}

int CodedValue(const std::filesystem::path& rgb, const std::filesystem::path& depth,
               const std::filesystem::path& out, Colorspace colorspace) {
  const PsfBank bank = TwoTapBank();
  CodeFrameOptions options;
  options.colorspace = colorspace;
  const CodedImageSimulator sim(bank, 8, 4, options.simulation);
  CodeFrame(sim, bank, {rgb, depth, {}, "f"}, options, out, 1);
  const Image coded = ReadImage(out);
  return static_cast<int>(std::lround(coded.At(3, 1, 0) * 255));
}

// Blurring in linear light: 0 and 255 mix to linear kStay = 0.3012, sRGB 0.5850 * 255 = 149.2
// -> 149. CodedVO's raw blurring (srgb-as-linear) gives 76.8, which we round to 77 (truncation
// would give 76).
TEST(CodeFrame, LinearisesSrgbAndRounds) {
  testing::TempDir dir;
  WriteColumns(dir / "rgb.png", dir / "depth.png");
  EXPECT_EQ(CodedValue(dir / "rgb.png", dir / "depth.png", dir / "a.png", Colorspace::kSrgb), 149);
  EXPECT_EQ(
      CodedValue(dir / "rgb.png", dir / "depth.png", dir / "b.png", Colorspace::kSrgbAsLinear), 77);
  // EXR output stays linear.
  const PsfBank bank = TwoTapBank();
  CodeFrameOptions options;
  const CodedImageSimulator sim(bank, 8, 4, options.simulation);
  CodeFrame(sim, bank, {dir / "rgb.png", dir / "depth.png", {}, "f"}, options, dir / "c.exr", 1);
  EXPECT_NEAR(ReadImage(dir / "c.exr").At(3, 2, 1), kStay, 1e-6);
}

TEST(CodeFrame, MismatchedSizesNameTheFile) {
  testing::TempDir dir;
  WriteImage(dir / "rgb.png", Image(8, 4, 3, 0.5f));
  WriteDepth(dir / "depth.exr", Image(7, 4, 1, 1.0f), 1);
  const PsfBank bank = TwoTapBank();
  try {
    ReadFrameScene({dir / "rgb.png", dir / "depth.exr", {}, "f"}, {}, bank);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("depth.exr: depth is 7x4 but the RGB image"),
              std::string::npos)
        << e.what();
  }
}

// linear/NNNNNN.exr (HDR, padded by the guard band): the linear model codes it cropped to the
// depth's size, scales by the exposure and clips only in the 8-bit output. The layered model
// codes it too when the frame has no layers/; a frame without linear/ keeps rgb/.
TEST(CodeFrame, LinearModelCodesHdrRadianceTimesExposure) {
  testing::TempDir dir;
  const int g = 2;
  Image radiance(8 + 2 * g, 4 + 2 * g, 3, 0.1f);
  radiance.At(g + 5, g + 1, 0) = 6.0f;  // Brighter than the sensor's 1.
  WriteImage(dir / "linear.exr", radiance);
  WriteColumns(dir / "rgb.png", dir / "depth.png");
  CodeFrameFiles files{dir / "rgb.png", dir / "depth.png", {}, "f", g, 0.5};
  files.linear = dir / "linear.exr";
  CodeFrameOptions options;
  EXPECT_EQ(ChooseFrameInput(files, options), FrameInput::kLinear);
  const LayerScene scene = ReadFrameScene(files, options, TwoTapBank());
  ASSERT_EQ(scene.width(), 8);
  EXPECT_FLOAT_EQ(scene.SharedRadiance()[(1 * 8 + 5) * 3], 6.0f);
  const PsfBank bank = TwoTapBank();
  const CodedImageSimulator sim(bank, 8, 4, options.simulation);
  CodeFrame(sim, bank, files, options, dir / "c.exr", 1);
  const Image coded = ReadImage(dir / "c.exr");
  // Not clipped before the blur: 6 stays 6, its neighbours 0.1, and the exposure is 0.5.
  EXPECT_NEAR(coded.At(5, 1, 0), 0.5 * (6.0 * kStay + 0.1 * (1 - kStay)), 1e-5);
  EXPECT_NEAR(coded.At(6, 1, 0), 0.5 * (6.0 * (1 - kStay) + 0.1 * kStay), 1e-5);
  EXPECT_NEAR(coded.At(2, 2, 1), 0.5 * 0.1, 1e-6);
  options.simulation.model = CodingModel::kLayered;
  EXPECT_EQ(ChooseFrameInput(files, options), FrameInput::kLinear);
  const CodedImageSimulator layered_sim(bank, 8, 4, options.simulation);
  CodeFrame(layered_sim, bank, files, options, dir / "l.exr", 1);
  // A lone bright pixel in front of the same-layer background: the layered model blurs it as
  // the linear one does, unclipped.
  EXPECT_NEAR(ReadImage(dir / "l.exr").At(5, 1, 0), coded.At(5, 1, 0), 1e-5);
  files.layers = dir / "layers.exr";
  EXPECT_EQ(ChooseFrameInput(files, options), FrameInput::kLayers);
  files.layers.clear();
  files.linear.clear();
  EXPECT_EQ(ChooseFrameInput(files, options), FrameInput::kRgb);
  files.linear = dir / "linear.exr";
  // A radiance image that is not the depth size plus the guard band names the file.
  files.guard_px = 1;
  options.simulation.model = CodingModel::kLinear;
  EXPECT_NE(testing::ErrorOf([&] {
              ReadFrameScene(files, options, bank);
            }).find("linear.exr: radiance is 12x8 but depth is 8x4 (guard band 1 pixels)"),
            std::string::npos);
  files.guard_px = 0;
  Image small(8, 4, 3, 0.1f);
  small.At(3, 2, 1) = std::nanf("");
  WriteImage(dir / "linear.exr", small);
  EXPECT_NE(testing::ErrorOf([&] {
              ReadFrameScene(files, options, bank);
            }).find("linear.exr: radiance at pixel (3, 2) is nan"),
            std::string::npos);
}

// layers/NNNNNN.exr: deep samples in OpenEXR's convention, read into coverage M_k and radiance
// L_k: x < 3 all layer 0; else 0.25 layer 0 and 0.75 layer 1.
TEST(CodeFrame, ReadsDeepLayerStacksAndRejectsBadOnes) {
  testing::TempDir dir;
  const int w = 6, h = 5;
  const PsfBank bank = TwoTapBank();
  const DeepLayers deep = testing::DeepFromShares(
      w, h, bank.depths_m, 0,
      [](int x, int, int k) { return x < 3 ? (k == 0 ? 1.0f : 0.0f) : (k == 0 ? 0.25f : 0.75f); },
      [](int, int, int k, int c) { return 0.1f * (c + 1) + 0.3f * k; });
  WriteDeepLayers(dir / "layers.exr", deep);
  const LayerScene scene = ReadLayerStack(dir / "layers.exr", bank.depths_m, 0);
  ASSERT_EQ(scene.width(), w);
  EXPECT_EQ(scene.SampleEnd(0) - scene.SampleBegin(0), 1u);  // Only the occupied layer.
  EXPECT_FLOAT_EQ(scene.Mask(0, 0), 1.0f);
  EXPECT_FLOAT_EQ(scene.Mask(1, 0), 0.0f);
  EXPECT_FLOAT_EQ(scene.Mask(0, 4), 0.25f);
  EXPECT_FLOAT_EQ(scene.Mask(1, 4), 0.75f);
  EXPECT_NEAR(scene.Radiance(1, 4, 2), 0.6f, 3e-4);  // Half precision.
  EXPECT_NEAR(scene.Contribution(1, 4, 2), 0.75f * 0.6f, 3e-4);
  EXPECT_NEAR(scene.Composite().At(4, 0, 0), 0.25f * 0.1f + 0.75f * 0.4f, 3e-4);
  // The layered model uses the stack, not the depth map.
  CodeFrameOptions options;
  options.simulation.model = CodingModel::kLayered;
  WriteDepth(dir / "depth.exr", Image(w, h, 1, 100.0f), 1);
  WriteImage(dir / "rgb.exr", Image(w, h, 3, 0.9f));
  const LayerScene used =
      ReadFrameScene({dir / "rgb.exr", dir / "depth.exr", dir / "layers.exr", "f"}, options, bank);
  EXPECT_FALSE(used.HasLabels());
  EXPECT_FLOAT_EQ(used.Mask(0, 0), 1.0f);
  const auto error_of = [&](const std::function<void()>& f) -> std::string {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "(no error)";
  };
  // Rendered for other depths or another guard band than the frame's: errors naming the file.
  EXPECT_NE(error_of([&] {
              ReadLayerStack(dir / "layers.exr", {1.0, 2.0, 4.0}, 0);
            }).find("layers.exr: was rendered for 2 layer depths"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              ReadLayerStack(dir / "layers.exr", bank.depths_m, 1);
            }).find("layers.exr: has a guard band of 0 px"),
            std::string::npos);
  // A dense A.k/R.k/G.k/B.k stack (the old format) is refused with a clear error.
  ImageWriteOptions write;
  for (int k = 0; k < 2; ++k)
    for (const char* p : {"A", "R", "G", "B"})
      write.channel_names.push_back(std::string(p) + "." + std::to_string(k));
  WriteImage(dir / "dense.exr", Image(w, h, 8, 0.5f), write);
  EXPECT_NE(error_of([&] {
              ReadLayerStack(dir / "dense.exr", bank.depths_m, 0);
            }).find("dense.exr: is not a deep scanline OpenEXR image"),
            std::string::npos);
}

// A deep stack with up to three samples per pixel codes (FFT, sparse) as the equivalent dense
// layer-major stack does (direct evaluation), to float tolerance.
TEST(CodeFrame, DeepStackCodesAsTheEquivalentDenseStack) {
  testing::TempDir dir;
  const PsfBank bank = testing::AsymmetricBank(4, 5);
  const int w = 30, h = 26;
  const Image tex = testing::Texture(w, h, 12);
  const DeepLayers deep = testing::DeepFromShares(
      w, h, bank.depths_m, 0,
      [](int x, int y, int k) {
        const float a = std::clamp((x - 8.0f) / 10.0f, 0.0f, 1.0f), b = y < 13 ? 0.3f : 0.0f;
        const float shares[4] = {b * a, (1 - b) * a, 0.0f, 1 - a};
        return shares[k];
      },
      [&](int x, int y, int k, int c) { return tex.At(x, y, c) * (1.0f + 0.2f * k); });
  WriteDeepLayers(dir / "layers.exr", deep);
  const DeepLayers back = ReadDeepLayers(dir / "layers.exr");
  const LayerScene sparse = ReadLayerStack(dir / "layers.exr", bank.depths_m, 0);
  const LayerScene dense = testing::DenseSceneOf(back);
  CodedImageOptions layered;
  layered.model = CodingModel::kLayered;
  layered.fft_size = 16;
  const Image fft = CodedImageSimulator(bank, w, h, layered).Simulate(sparse, 2);
  const Image direct = SimulateDirect(bank, dense, layered, {}, 1);
  EXPECT_LT(testing::MaxAbsDiff(fft, direct), 3e-5);
  EXPECT_GT(testing::MaxAbsDiff(fft, Image(w, h, 3)), 0.1);  // Not trivially zero.
}

TEST(CodeFrame, OptionsFromJsonRejectUnknownKeys) {
  CodeFrameOptions options;
  options.ReadJson({{"model", "layered"}, {"noise", {{"model", "gaussian"}, {"sigma", 0.02}}}},
                   "c.json");
  EXPECT_EQ(options.simulation.model, CodingModel::kLayered);
  EXPECT_EQ(options.noise.model, NoiseModel::kGaussian);
  EXPECT_DOUBLE_EQ(options.noise.gaussian_sigma, 0.02);
  try {
    options.ReadJson({{"modle", "linear"}}, "c.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("modle"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("c.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(options.ReadJson({{"png_bits", 12}}, "c.json"), Error);
}

double Mean(const std::vector<float>& v) {
  double s = 0;
  for (float x : v)
    s += x;
  return s / v.size();
}

double Variance(const std::vector<float>& v) {
  const double m = Mean(v);
  double s = 0;
  for (float x : v)
    s += (x - m) * (x - m);
  return s / (v.size() - 1);
}

TEST(SensorNoise, DeterministicPerSeedAndFrame) {
  SensorNoiseOptions options;
  options.model = NoiseModel::kPoissonGaussian;
  options.seed = 7;
  Image a(50, 40, 3, 0.3f), b = a, c = a, d = a;
  AddSensorNoise(options, FrameKey("000001"), &a);
  AddSensorNoise(options, FrameKey("000001"), &b);
  AddSensorNoise(options, FrameKey("000002"), &c);
  options.seed = 8;
  AddSensorNoise(options, FrameKey("000001"), &d);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_NE(a.pixels, c.pixels);
  EXPECT_NE(a.pixels, d.pixels);
  // The generator is a pure function of its inputs: pinned values guard against accidental
  // changes (which would silently change every noisy dataset).
  EXPECT_EQ(CounterRng(1).Bits(0), 627405149472732430ull);
  EXPECT_NE(CounterRng(1).Bits(0), CounterRng(2).Bits(0));
  options.model = NoiseModel::kNone;
  Image e(4, 4, 3, 0.3f);
  AddSensorNoise(options, 1, &e);
  EXPECT_EQ(e.pixels, Image(4, 4, 3, 0.3f).pixels);
}

TEST(SensorNoise, GaussianAndPoissonGaussianStatistics) {
  const int n = 200000;
  SensorNoiseOptions options;
  options.model = NoiseModel::kGaussian;
  options.gaussian_sigma = 0.05;
  Image g(n, 1, 1, 0.5f);
  AddSensorNoise(options, 3, &g);
  EXPECT_NEAR(Mean(g.pixels), 0.5, 4 * 0.05 / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(Variance(g.pixels)), 0.05, 0.05 * 0.01);

  // Large lambda (PTRS branch): mean v, variance (v W + read^2) / W^2.
  options.model = NoiseModel::kPoissonGaussian;
  options.full_well_electrons = 1000;
  options.read_noise_electrons = 5;
  Image p(n, 1, 1, 0.3f);
  AddSensorNoise(options, 4, &p);
  const double var = (300.0 + 25.0) / 1e6;
  EXPECT_NEAR(Mean(p.pixels), 0.3, 4 * std::sqrt(var / n));
  EXPECT_NEAR(Variance(p.pixels) / var, 1.0, 0.02);

  // Small lambda (multiplication branch), no read noise: integer electron counts, Poisson(2).
  options.read_noise_electrons = 0;
  Image s(n, 1, 1, 0.002f);
  AddSensorNoise(options, 5, &s);
  EXPECT_NEAR(Mean(s.pixels) * 1000, 2.0, 4 * std::sqrt(2.0 / n));
  EXPECT_NEAR(Variance(s.pixels) * 1e6 / 2.0, 1.0, 0.03);
  int zeros = 0;
  for (float v : s.pixels) {
    const double e = v * 1000.0;
    ASSERT_NEAR(e, std::round(e), 1e-3);
    zeros += e < 0.5;
  }
  EXPECT_NEAR(zeros / static_cast<double>(n), std::exp(-2.0), 0.005);  // P(0) = e^-2.
}

}  // namespace
}  // namespace codedvo::optics
