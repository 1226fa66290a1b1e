// Coded-image simulation: models against independent direct sums, orientation, borders, layer
// assignment, layer stacks and thread safety.
#include "optics/coded_image.h"

#include <gtest/gtest.h>

#include <thread>

#include "core/error.h"
#include "optics/coded_image_direct.h"
#include "tests/optics/coded_test_util.h"

namespace codedvo::optics {
namespace {

using testing::AsymmetricBank;
using testing::ConvolveAt;
using testing::LabelScene;
using testing::MaxAbsDiff;
using testing::Texture;

CodedImageOptions Options(CodingModel model, BorderMode border = BorderMode::kZero,
                          int fft_size = 0) {
  CodedImageOptions options;
  options.model = model;
  options.border = border;
  options.fft_size = fft_size;
  return options;
}

// A fronto-parallel plane at bank depth j gives I * h_j (linear) and I * h_j / sum(h_j)
// (layered) in the interior; any other layer's PSF (e.g. a reversed pairing) is far off.
TEST(CodedImage, SinglePlaneGivesTheConvolutionWithItsOwnPsf) {
  const PsfBank bank = AsymmetricBank(5, 7);
  const Image rgb = Texture(45, 38, 3);
  for (int j : {1, 3}) {
    const LayerScene scene = LabelScene(
        rgb, [&](int, int) { return j; }, 5);
    for (CodingModel model : {CodingModel::kLinear, CodingModel::kLayered}) {
      const Image out = CodedImageSimulator(bank, 45, 38, Options(model, BorderMode::kZero, 16))
                            .Simulate(scene, 2);
      double worst = 0, reversed = 0;
      for (int y = 3; y < 35; ++y) {
        for (int x = 3; x < 42; ++x) {
          for (int c = 0; c < 3; ++c) {
            const double norm = model == CodingModel::kLayered ? bank.Sum(j, c) : 1.0;
            const double norm_rev = model == CodingModel::kLayered ? bank.Sum(4 - j, c) : 1.0;
            const double expected = ConvolveAt(bank, j, rgb, x, y, c) / norm;
            worst = std::max(worst, std::fabs(out.At(x, y, c) - expected));
            reversed = std::max(
                reversed,
                std::fabs(out.At(x, y, c) - ConvolveAt(bank, 4 - j, rgb, x, y, c) / norm_rev));
          }
        }
      }
      EXPECT_LT(worst, 2e-5) << CodingModelName(model) << " j=" << j;
      EXPECT_GT(reversed, 0.05) << CodingModelName(model) << " j=" << j;
    }
  }
}

// A two-plane occlusion edge (plus a near square and a far corner) against the direct, term by
// term evaluation of both models, on several tilings and both borders.
TEST(CodedImage, OcclusionEdgeMatchesTheDirectModels) {
  const PsfBank bank = AsymmetricBank(4, 7);
  const Image rgb = Texture(40, 33, 5);
  const LayerScene scene = LabelScene(
      rgb,
      [](int x, int y) {
        if (x >= 12 && x < 20 && y >= 10 && y < 18) return 0;  // Near square.
        if (x > 30 && y > 24) return 3;                        // Far corner.
        return x < 22 ? 1 : 2;                                 // Vertical edge.
      },
      4);
  for (CodingModel model : {CodingModel::kLinear, CodingModel::kLayered}) {
    for (BorderMode border : {BorderMode::kZero, BorderMode::kReflect}) {
      const Image direct = SimulateDirect(bank, scene, Options(model, border), {}, 2);
      for (int n : {0, 14, 24}) {
        const Image fft =
            CodedImageSimulator(bank, 40, 33, Options(model, border, n)).Simulate(scene, 2);
        EXPECT_LT(MaxAbsDiff(fft, direct), 3e-5)
            << CodingModelName(model) << " " << BorderModeName(border) << " n=" << n;
      }
    }
  }
  // The two models differ at the edge (occlusion matters) but agree far from it, up to the
  // layered model's normalisation by the PSF sum.
  const Image linear = SimulateDirect(bank, scene, Options(CodingModel::kLinear), {}, 1);
  const Image layered = SimulateDirect(bank, scene, Options(CodingModel::kLayered), {}, 1);
  EXPECT_NEAR(layered.At(5, 28, 0), linear.At(5, 28, 0) / bank.Sum(1, 0), 1e-5);
  EXPECT_GT(std::fabs(layered.At(22, 5, 0) - linear.At(22, 5, 0) / bank.Sum(2, 0)), 1e-3);
}

// Automatic tile size: each frame takes N0 = 64 or 128 by its estimated transforms (a 128
// transform costs 4 of 64). Blocks of 30 px hold few layers per 64 tile and more per 128 tile:
// N0 wins. Random per-pixel layers put every layer in every tile: 128 wins. Either way the
// image is exactly what a simulator fixed to that size gives.
TEST(CodedImage, AutomaticTileSizeFollowsTheLayersPerTile) {
  const PsfBank bank = AsymmetricBank(27, 23);
  const Image rgb = Texture(300, 220, 3);
  const LayerScene blocks = LabelScene(
      rgb, [](int x, int y) { return (x / 30 + 3 * (y / 30)) % 27; }, 27);
  const LayerScene random = LabelScene(
      rgb, [](int x, int y) { return static_cast<int>((x * 7919u + y * 104729u) % 27u); }, 27);
  for (CodingModel model : {CodingModel::kLinear, CodingModel::kLayered}) {
    const CodedImageSimulator automatic(bank, 300, 220, Options(model));
    EXPECT_EQ(automatic.fft_sizes(), (std::vector<int>{64, 128}));
    for (const auto& [scene, expected] : {std::pair{&blocks, 64}, std::pair{&random, 128}}) {
      int used = 0;
      const Image out = automatic.Simulate(*scene, 2, &used);
      EXPECT_EQ(used, expected) << CodingModelName(model);
      const CodedImageSimulator fixed(bank, 300, 220, Options(model, BorderMode::kZero, used));
      EXPECT_EQ(out.pixels, fixed.Simulate(*scene, 2).pixels) << CodingModelName(model);
    }
  }
  // A fixed size, or an image a 128 tile covers, has one tiling.
  EXPECT_EQ(
      CodedImageSimulator(bank, 300, 220, Options(CodingModel::kLinear, BorderMode::kZero, 64))
          .fft_sizes(),
      (std::vector<int>{64}));
  EXPECT_EQ(CodedImageSimulator(bank, 100, 80, Options(CodingModel::kLinear)).fft_sizes(),
            (std::vector<int>{64}));
}

// The layered model's normalisation: a uniform radiance stays exactly that radiance, whatever
// the occlusions and PSF sums, up to the image border (zero border included). So no energy is
// lost to the E_k guard.
TEST(CodedImage, LayeredModelPreservesUniformRadiance) {
  const PsfBank bank = AsymmetricBank(4, 9);
  Image rgb(37, 29, 3, 0.6f);
  const LayerScene scene = LabelScene(
      rgb, [](int x, int y) { return (x * 7 + y * 3) / 11 % 4; }, 4);
  for (BorderMode border : {BorderMode::kZero, BorderMode::kReflect}) {
    const Image out = CodedImageSimulator(bank, 37, 29, Options(CodingModel::kLayered, border, 32))
                          .Simulate(scene, 1);
    for (float v : out.pixels)
      ASSERT_NEAR(v, 0.6f, 2e-5);
  }
}

// out(p) = sum_q h(q) in(p - q): a PSF whose only non-zero sample sits at offset (+2, +1)
// (column K/2 + 2, row K/2 + 1) moves a point 2 pixels right and 1 down. Cross-correlation
// would move it left and up.
TEST(CodedImage, OffCentreImpulseShiftsTheImageTheRightWay) {
  const int kernel = 7, r = 3;
  const PsfBank bank = testing::MakeBank({1.0, 2.0}, kernel, [&](int, int row, int col, int) {
    return row == r + 1 && col == r + 2 ? 1.0 : 0.0;
  });
  Image rgb(20, 16, 3, 0.0f);
  for (int c = 0; c < 3; ++c)
    rgb.At(8, 6, c) = 1.0f;
  const LayerScene scene = LabelScene(
      rgb, [](int, int) { return 1; }, 2);
  for (CodingModel model : {CodingModel::kLinear, CodingModel::kLayered}) {
    const Image out = CodedImageSimulator(bank, 20, 16, Options(model)).Simulate(scene, 1);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 20; ++x)
        EXPECT_NEAR(out.At(x, y, 1), x == 10 && y == 7 ? 1.0f : 0.0f, 1e-5)
            << CodingModelName(model) << " at " << x << "," << y;
  }
}

// Zero border: samples outside are 0. Reflect: mirrored without repeating the edge pixel.
TEST(CodedImage, BorderModes) {
  const int r = 1;
  // Half the light lands one pixel left, half one pixel right.
  const PsfBank bank = testing::MakeBank(
      {1.0}, 3, [&](int, int row, int col, int) { return row == r && col != r ? 0.5 : 0.0; });
  Image rgb(6, 3, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 6; ++x)
      for (int c = 0; c < 3; ++c)
        rgb.At(x, y, c) = 0.1f * (x + 1);  // 0.1 .. 0.6 along x.
  const LayerScene scene = LabelScene(
      rgb, [](int, int) { return 0; }, 1);
  const Image zero =
      CodedImageSimulator(bank, 6, 3, Options(CodingModel::kLinear)).Simulate(scene, 1);
  const Image reflect =
      CodedImageSimulator(bank, 6, 3, Options(CodingModel::kLinear, BorderMode::kReflect))
          .Simulate(scene, 1);
  EXPECT_NEAR(zero.At(0, 1, 0), 0.5 * 0.2, 1e-6);  // in(-1) = 0.
  EXPECT_NEAR(reflect.At(0, 1, 0), 0.2, 1e-6);     // in(-1) = in(1).
  EXPECT_NEAR(zero.At(5, 1, 0), 0.5 * 0.5, 1e-6);  // in(6) = 0.
  EXPECT_NEAR(reflect.At(5, 1, 0), 0.5, 1e-6);     // in(6) = in(4).
  EXPECT_NEAR(zero.At(2, 1, 0), 0.3, 1e-6);        // Interior: (0.2 + 0.4) / 2.
  EXPECT_NEAR(reflect.At(2, 1, 0), 0.3, 1e-6);
}

TEST(LayerAssignment, NearestInInverseDepthWithClampedEnds) {
  const std::vector<double> depths = {0.5, 1.0, 2.0, 4.0};  // 1/d: 2, 1, 0.5, 0.25.
  EXPECT_EQ(NearestLayerInInverseDepth(0.1, depths), 0);    // Nearer than the range.
  EXPECT_EQ(NearestLayerInInverseDepth(0.66, depths), 0);   // 1/d = 1.52 > 1.5.
  EXPECT_EQ(NearestLayerInInverseDepth(0.68, depths), 1);
  EXPECT_EQ(NearestLayerInInverseDepth(1.45, depths), 2);  // Nearest in depth would be 1.
  EXPECT_EQ(NearestLayerInInverseDepth(2.6, depths), 2);
  EXPECT_EQ(NearestLayerInInverseDepth(2.7, depths), 3);
  EXPECT_EQ(NearestLayerInInverseDepth(4.0, depths), 3);
  EXPECT_EQ(NearestLayerInInverseDepth(1e6, depths), 3);  // Beyond the range: far layer.
}

TEST(LayerAssignment, InvalidDepthIsAnErrorWithItsCountOrIsMapped) {
  Image depth(3, 2, 1, 1.0f);
  depth.pixels[0] = 0.0f;
  depth.pixels[1] = -2.0f;
  depth.pixels[2] = std::nanf("");
  depth.pixels[3] = INFINITY;
  const std::vector<double> depths = {0.5, 1.0, 2.0};
  try {
    AssignLayers(depth, depths, InvalidDepthPolicy::kError, "d.exr");
    FAIL() << "no error";
  } catch (const Error& e) {
    // The library names the field (invalid_depth), never the CLI flag.
    EXPECT_EQ(std::string(e.what()),
              "d.exr: 4 of 6 depth values are invalid (0, negative, NaN or inf); set "
              "invalid_depth to far or near to map them");
  }
  const auto far = AssignLayers(depth, depths, InvalidDepthPolicy::kFar, "d.exr");
  const auto near = AssignLayers(depth, depths, InvalidDepthPolicy::kNear, "d.exr");
  EXPECT_EQ(far, (std::vector<uint16_t>{2, 2, 2, 2, 1, 1}));
  EXPECT_EQ(near, (std::vector<uint16_t>{0, 0, 0, 0, 1, 1}));
}

// A layer stack with hard 0/1 coverage and the shared image as every layer's radiance is the
// depth-map scene; with fractional coverage and distinct layer radiance the FFT simulator
// matches the direct evaluation.
TEST(CodedImage, LayerStackInput) {
  const PsfBank bank = AsymmetricBank(3, 5);
  const int w = 30, h = 26;
  const Image rgb = Texture(w, h, 9);
  auto label = [](int x, int y) { return x + y < 20 ? 0 : (x < 18 ? 1 : 2); };
  const LayerScene labelled = LabelScene(rgb, label, 3);
  const size_t pixels = rgb.PixelCount();
  std::vector<float> hard(3 * pixels, 0.0f), radiance(3 * pixels * 3);
  for (size_t p = 0; p < pixels; ++p) {
    hard[label(p % w, p / w) * pixels + p] = 1.0f;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c)
        radiance[(k * pixels + p) * 3 + c] = rgb.pixels[p * 3 + c];
  }
  const LayerScene stack = LayerScene::FromLayers(w, h, 3, hard, radiance);
  const CodedImageSimulator layered(bank, w, h,
                                    Options(CodingModel::kLayered, BorderMode::kZero, 16));
  EXPECT_LT(MaxAbsDiff(layered.Simulate(stack, 2), layered.Simulate(labelled, 2)), 1e-6);

  // Fractional coverage: a soft edge between layers 0 and 2, and distinct layer radiance.
  std::vector<float> soft(3 * pixels, 0.0f);
  const Image other = Texture(w, h, 10);
  for (size_t p = 0; p < pixels; ++p) {
    const float a = std::clamp((static_cast<float>(p % w) - 10.0f) / 8.0f, 0.0f, 1.0f);
    soft[0 * pixels + p] = a * 0.7f;
    soft[1 * pixels + p] = a * 0.3f;
    soft[2 * pixels + p] = 1.0f - a;
    for (int c = 0; c < 3; ++c)
      radiance[(2 * pixels + p) * 3 + c] = other.pixels[p * 3 + c];
  }
  const LayerScene fractional = LayerScene::FromLayers(w, h, 3, soft, radiance);
  for (CodingModel model : {CodingModel::kLinear, CodingModel::kLayered}) {
    const Image direct = SimulateDirect(bank, fractional, Options(model), {}, 1);
    const Image fft = CodedImageSimulator(bank, w, h, Options(model, BorderMode::kZero, 16))
                          .Simulate(fractional, 2);
    EXPECT_LT(MaxAbsDiff(fft, direct), 3e-5) << CodingModelName(model);
  }
}

// Results do not depend on the thread count, and concurrent Simulate calls on one simulator
// give the same images.
TEST(CodedImage, ThreadCountAndConcurrentCallsDoNotChangeResults) {
  const PsfBank bank = AsymmetricBank(4, 7);
  const Image rgb = Texture(70, 50, 11);
  const LayerScene scene = LabelScene(
      rgb, [](int x, int y) { return (x / 9 + y / 13) % 4; }, 4);
  const CodedImageSimulator sim(bank, 70, 50,
                                Options(CodingModel::kLayered, BorderMode::kZero, 16));
  const Image one = sim.Simulate(scene, 1);
  EXPECT_EQ(sim.Simulate(scene, 3).pixels, one.pixels);
  // SimulateInto reuses a buffer with stale contents (the linear model must clear it first).
  for (CodingModel model : {CodingModel::kLinear, CodingModel::kLayered}) {
    const CodedImageSimulator reuse(bank, 70, 50, Options(model, BorderMode::kZero, 16));
    Image out(70, 50, 3, 7.0f);
    reuse.SimulateInto(scene, 2, &out);
    EXPECT_EQ(out.pixels, reuse.Simulate(scene, 1).pixels) << CodingModelName(model);
  }
  Image a, b;
  std::thread ta([&] { a = sim.Simulate(scene, 2); });
  std::thread tb([&] { b = sim.Simulate(scene, 1); });
  ta.join();
  tb.join();
  EXPECT_EQ(a.pixels, one.pixels);
  EXPECT_EQ(b.pixels, one.pixels);
}

TEST(CodedImage, RejectsMismatchedScenesAndBadOptions) {
  const PsfBank bank = AsymmetricBank(3, 5);
  const CodedImageSimulator sim(bank, 10, 8, Options(CodingModel::kLinear));
  const LayerScene wrong_size = LabelScene(
      Texture(9, 8, 1), [](int, int) { return 0; }, 3);
  EXPECT_THROW(sim.Simulate(wrong_size, 1), Error);
  const LayerScene wrong_layers = LabelScene(
      Texture(10, 8, 1), [](int, int) { return 0; }, 2);
  EXPECT_THROW(sim.Simulate(wrong_layers, 1), Error);
  EXPECT_THROW(
      CodedImageSimulator(bank, 10, 8, Options(CodingModel::kLinear, BorderMode::kZero, 8)),
      Error);  // Too small for K = 5.
  EXPECT_THROW(ParseCodingModel("gather"), Error);
  EXPECT_THROW(ParseBorderMode("wrap"), Error);
  EXPECT_EQ(AutomaticFftSize(23), 64);
  EXPECT_EQ(AutomaticFftSize(33), 128);
  EXPECT_EQ(AutomaticFftSize(61), 256);
}

}  // namespace
}  // namespace codedvo::optics
