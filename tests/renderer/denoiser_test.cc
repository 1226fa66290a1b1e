// Denoiser (renderer/denoiser.h): exact on noise-free input, lower error on noisy input without
// blurring texture or crossing depth edges, layers rescaled to the denoised pixel, thread-count
// independence, and on a rendered room: 8 spp denoised beats 64 spp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/deep_layers.h"
#include "renderer/denoiser.h"
#include "renderer/handheld_trajectory.h"
#include "renderer/path_tracer.h"
#include "renderer/ray_caster.h"
#include "scenes/builtin_scenes.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

// A synthetic frame: radiance = albedo x illumination (+ noise), with its guides.
struct Frame {
  Image truth, noisy, depth;
  GuideBuffers guides;
};

// Uniform in [-1, 1) from a 64-bit LCG (deterministic on every platform).
float Uniform(uint64_t* state) {
  *state = *state * 6364136223846793005ull + 1442695040888963407ull;
  return static_cast<float>((*state >> 40) * (1.0 / (1ull << 23)) - 1.0);
}

// W x H frame facing the camera: a 4-px albedo checker (0.2 / 0.8), illumination `light` left of
// column split and `light_right` right of it, depth 1 m and depth_right; noise of standard
// deviation sigma (uniform, so sigma = a / sqrt(3)) on the radiance, its variance in the guides.
Frame MakeFrame(int w, int h, float sigma, int split = 1 << 20, float light = 0.5f,
                float light_right = 0.5f, float depth_right = 1.0f) {
  Frame f;
  f.truth = Image(w, h, 3);
  f.noisy = Image(w, h, 3);
  f.depth = Image(w, h, 1);
  f.guides.albedo = Image(w, h, 3);
  f.guides.normal = Image(w, h, 3);
  f.guides.luminance_variance = Image(w, h, 1, sigma * sigma);
  uint64_t state = 7;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool right = x >= split;
      const float a = ((x / 4 + y / 4) % 2) ? 0.8f : 0.2f;
      f.depth.At(x, y) = right ? depth_right : 1.0f;
      f.guides.normal.At(x, y, 2) = -1.0f;
      const float noise = sigma * std::sqrt(3.0f) * Uniform(&state);
      for (int c = 0; c < 3; ++c) {
        f.guides.albedo.At(x, y, c) = a;
        f.truth.At(x, y, c) = a * (right ? light_right : light);
        f.noisy.At(x, y, c) = f.truth.At(x, y, c) + a * noise;
      }
    }
  return f;
}

double Rmse(const Image& a, const Image& b) {
  double e = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i)
    e += std::pow(a.pixels[i] - b.pixels[i], 2);
  return std::sqrt(e / a.pixels.size());
}

// Sum of squared horizontal and vertical differences of channel 1 (texture detail).
double GradientEnergy(const Image& img) {
  double e = 0;
  for (int y = 0; y + 1 < img.height; ++y)
    for (int x = 0; x + 1 < img.width; ++x) {
      e += std::pow(img.At(x + 1, y, 1) - img.At(x, y, 1), 2);
      e += std::pow(img.At(x, y + 1, 1) - img.At(x, y, 1), 2);
    }
  return e;
}

TEST(Denoiser, LeavesANoiseFreeTexturedImageAsItIs) {
  const Frame f = MakeFrame(40, 32, 0.0f);
  const Image out = Denoise(f.truth, f.depth, f.guides, DenoiserOptions(), 2);
  ASSERT_EQ(out.pixels.size(), f.truth.pixels.size());
  for (size_t i = 0; i < out.pixels.size(); ++i)
    EXPECT_NEAR(out.pixels[i], f.truth.pixels[i], 1e-5f) << i;
}

TEST(Denoiser, RemovesNoiseButKeepsTheTexture) {
  const Frame f = MakeFrame(64, 48, 0.1f);
  const Image out = Denoise(f.noisy, f.depth, f.guides, DenoiserOptions(), 2);
  const double before = Rmse(f.noisy, f.truth), after = Rmse(out, f.truth);
  EXPECT_LT(after, before / 4) << before << " -> " << after;
  // The checker survives: its gradient energy is within 10 % of the noise-free image's (noise
  // adds energy, blur removes it).
  const double truth = GradientEnergy(f.truth);
  EXPECT_NEAR(GradientEnergy(out) / truth, 1.0, 0.1);
  EXPECT_GT(GradientEnergy(f.noisy) / truth, 1.1);  // The noisy input would fail that.
}

// One sample of a rare bright path makes a pixel 10x its neighbours; the filter must not keep it.
TEST(Denoiser, SuppressesAFirefly) {
  Frame f = MakeFrame(32, 32, 0.02f);
  const float before = f.noisy.At(16, 16, 1);
  for (int c = 0; c < 3; ++c)
    f.noisy.At(16, 16, c) *= 10.0f;
  f.guides.luminance_variance.At(16, 16) = std::pow(10.0f * before, 2) / 8;
  const Image out = Denoise(f.noisy, f.depth, f.guides, DenoiserOptions(), 2);
  EXPECT_LT(out.At(16, 16, 1), 2.0f * f.truth.At(16, 16, 1)) << "noisy " << 10 * before;
}

TEST(Denoiser, DoesNotMixAcrossADepthEdge) {
  // Left: dark at 1 m; right: bright at 3 m. Without the depth guide the filter would blend them.
  const Frame f = MakeFrame(64, 48, 0.05f, 32, 0.2f, 0.8f, 3.0f);
  const Image out = Denoise(f.noisy, f.depth, f.guides, DenoiserOptions(), 2);
  for (int x : {30, 31, 32, 33}) {
    double sum = 0, truth = 0;
    for (int y = 0; y < 48; ++y) {
      sum += out.At(x, y, 1);
      truth += f.truth.At(x, y, 1);
    }
    EXPECT_NEAR(sum / 48, truth / 48, 0.01) << "column " << x;
  }
}

TEST(Denoiser, SameOutputForOneAndTwoThreads) {
  const Frame f = MakeFrame(37, 29, 0.1f, 20, 0.3f, 0.6f, 2.0f);
  const Image a = Denoise(f.noisy, f.depth, f.guides, DenoiserOptions(), 1);
  const Image b = Denoise(f.noisy, f.depth, f.guides, DenoiserOptions(), 2);
  EXPECT_EQ(0, std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * 4));
}

TEST(Denoiser, BadOptionsAndSizesNameTheProblem) {
  const Frame f = MakeFrame(8, 8, 0.1f);
  DenoiserOptions o;
  o.sigma_luminance = 0;
  EXPECT_THROW(o.Check(), Error);
  o = DenoiserOptions();
  o.iterations = 11;
  EXPECT_THROW(o.Check(), Error);
  const Image small(4, 8, 1);
  try {
    Denoise(f.noisy, small, f.guides, DenoiserOptions(), 1);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("differ in size"), std::string::npos) << e.what();
  }
}

TEST(Denoiser, RescaledLayersFlattenToTheDenoisedPixel) {
  // Pixel 0: two layers, half each; pixel 1: one layer with no radiance (the noisy pixel is 0).
  DeepLayers layers;
  layers.width = 2;
  layers.height = 1;
  layers.layer_depths_m = {1.0, 2.0};
  layers.sample_offsets = {0, 2, 3};
  layers.layer = {0, 1, 1};
  layers.depth_m = {1.0f, 2.0f, 2.0f};
  layers.alpha = {0.5f, 1.0f, 1.0f};
  layers.rgb = {0.1f, 0.2f, 0.3f, 0.3f, 0.2f, 0.1f, 0, 0, 0};
  Image noisy = FlattenDeepLayers(layers);
  Image denoised(2, 1, 3);
  denoised.pixels = {0.4f, 0.2f, 0.1f, 0.05f, 0.06f, 0.07f};
  RescaleLayers(noisy, denoised, &layers);
  const Image flat = FlattenDeepLayers(layers);
  for (size_t i = 0; i < flat.pixels.size(); ++i)
    EXPECT_NEAR(flat.pixels[i], denoised.pixels[i], 1e-6f) << i;
  // Red of pixel 0 flattened to 0.1 + 0.5 x 0.3 = 0.25: both samples are scaled by 0.4 / 0.25.
  EXPECT_NEAR(layers.rgb[0], 0.1f * 0.4f / 0.25f, 1e-6f);
  EXPECT_EQ(layers.alpha, (std::vector<float>{0.5f, 1.0f, 1.0f}));  // Coverage untouched.
}

// On a rendered room, 8 spp denoised has a lower error against a 256-spp reference than 64 spp
// without the denoiser (issue 10's target, at a test's size), and keeps the texture detail.
TEST(Denoiser, EightSppDenoisedBeatsSixtyFourSppOnTheLivingRoom) {
  const scenes::Scene scene = scenes::MakeBuiltinScene("livingroom", 1);
  const RayCaster caster(scene);
  HandheldOptions handheld;
  handheld.frames = 1;
  const Eigen::Isometry3d pose =
      MakeHandheldTrajectory(scene, caster, handheld).poses[0].WorldFromCam();
  const PinholeCamera camera = testing::SmallCamera(96, 72, 481.2 * 96 / 640);
  RenderOptions o;
  o.threads = 2;
  const auto render = [&](int spp, uint64_t seed, bool denoise) {
    o.spp = spp;
    o.seed = seed;
    o.denoise = denoise;
    return PathTracer(scene, o).Render(camera, pose, 0).linear;
  };
  const Image reference = render(256, 99, false);
  const double mean = [&] {
    double s = 0;
    for (float v : reference.pixels)
      s += v;
    return s / reference.pixels.size();
  }();
  const double denoised = Rmse(render(8, 1, true), reference) / mean;
  const double plain = Rmse(render(64, 1, false), reference) / mean;
  EXPECT_LT(denoised, plain) << "8 spp denoised " << denoised << ", 64 spp " << plain;
  const double detail = GradientEnergy(render(8, 1, true)) / GradientEnergy(reference);
  EXPECT_GT(detail, 0.8) << "texture detail kept";
}

}  // namespace
}  // namespace codedvo::renderer
