// Renderer analytic tests: furnace, planar depth, projection and pose convention, deep layer
// samples, thread-count determinism, Monte Carlo convergence.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/deep_layers.h"
#include "core/depth_layers.h"
#include "renderer/compact_texture.h"
#include "renderer/path_tracer.h"
#include "scenes/builtin_scenes.h"
#include "tests/renderer/test_scenes.h"

namespace codedvo::renderer {
namespace {

using scenes::Vec3f;
using testing::AddInwardCube;
using testing::AddQuad;
using testing::Diffuse;
using testing::SmallCamera;

// Per deep sample, the share T_i A_i of its pixel (OpenEXR's front-to-back "over").
std::vector<float> Shares(const DeepLayers& layers) {
  std::vector<float> share = SampleTransmittance(layers);
  for (size_t s = 0; s < share.size(); ++s)
    share[s] *= layers.alpha[s];
  return share;
}

// The share of pixel p in layer k (0 if the pixel has no sample there).
float LayerShare(const DeepLayers& layers, const std::vector<float>& shares, size_t p, int k) {
  for (uint32_t s = layers.sample_offsets[p]; s < layers.sample_offsets[p + 1]; ++s)
    if (layers.layer[s] == static_cast<uint32_t>(k)) return shares[s];
  return 0.0f;
}

double Mean(const Image& image) {
  double s = 0;
  for (float v : image.pixels)
    s += v;
  return s / image.pixels.size();
}

// Closed diffuse enclosure, emission E and albedo rho everywhere: L = E / (1 - rho).
TEST(PathTracer, FurnaceGivesEOverOneMinusRho) {
  for (float rho : {0.3f, 0.6f}) {
    scenes::Scene s;
    s.name = "furnace";
    s.materials.push_back(Diffuse(rho, 0.5f));
    AddInwardCube(&s, 1.0f, 0);
    RenderOptions o;
    o.spp = 64;
    o.max_bounces = 256;
    o.diffuse_only = true;
    o.threads = 2;
    const PathTracer tracer(s, o);
    const Image img =
        tracer.Render(SmallCamera(8, 8, 4.0), Eigen::Isometry3d::Identity(), 0).linear;
    // Standard error from the spread of pixel means.
    double mean = Mean(img), var = 0;
    for (float v : img.pixels)
      var += (v - mean) * (v - mean);
    const double se = std::sqrt(var / (img.pixels.size() - 1) / img.pixels.size());
    const double expected = 0.5 / (1.0 - rho);
    EXPECT_LT(se, 0.02 * expected);
    EXPECT_NEAR(mean, expected, 4 * se + 1e-3) << "rho " << rho;
  }
}

scenes::Scene Wall(float z) {
  scenes::Scene s;
  s.name = "wall";
  s.materials.push_back(Diffuse(0.5f, 1.0f));
  AddQuad(&s, {10, -10, z}, {-20, 0, 0}, {0, 20, 0}, 0);
  return s;
}

// A white rough metal under a white sky reflects all of it with the gltf model's energy
// compensation (single-scattering GGX alone returns about 0.8 at roughness 1), and the
// material model is recorded.
TEST(PathTracer, WhiteFurnaceWithARoughMetalStaysWhite) {
  scenes::Scene s;
  s.name = "metal floor";
  scenes::Material metal = Diffuse(1.0f);
  metal.metallic = 1.0f;
  metal.roughness = 1.0f;
  s.materials.push_back(metal);
  AddQuad(&s, {-50, -50, 1}, {100, 0, 0}, {0, 100, 0}, 0);  // z = 1, facing -z (the camera).
  RenderOptions o;
  o.spp = 256;
  o.max_bounces = 1;
  o.environment = {1, 1, 1};
  o.threads = 2;
  const Image img =
      PathTracer(s, o).Render(SmallCamera(8, 8, 8.0), Eigen::Isometry3d::Identity(), 0).linear;
  EXPECT_NEAR(Mean(img), 1.0, 0.01);
  o.material_model = MaterialModel::kBlender;  // Cycles' single-scattering GGX loses energy.
  const Image lossy =
      PathTracer(s, o).Render(SmallCamera(8, 8, 8.0), Eigen::Isometry3d::Identity(), 0).linear;
  EXPECT_LT(Mean(lossy), 0.9);
  EXPECT_EQ(o.ToJson()["material_model"], "blender");
}

TEST(PathTracer, FrontoParallelWallHasExactPlanarDepthAndIdentityLooksAlongPlusZ) {
  RenderOptions o;
  o.spp = 1;
  o.layer_depths_m = {0.5, 1.0, 2.5, 6.0};
  const scenes::Scene front = Wall(2.5f);
  const PathTracer tracer(front, o);
  const RenderedFrame f =
      tracer.Render(SmallCamera(32, 24, 20.0), Eigen::Isometry3d::Identity(), 0);
  for (float d : f.depth_m.pixels)
    ASSERT_NEAR(d, 2.5f, 2e-6);
  // Every sample's first hit is at z = 2.5: one deep sample per pixel, in layer 2 at its bank
  // depth, opaque, radiance = the pixel's.
  ASSERT_EQ(f.layers.PixelCount(), f.linear.PixelCount());
  ASSERT_EQ(f.layers.SampleCount(), f.layers.PixelCount());
  for (size_t p = 0; p < f.layers.PixelCount(); ++p) {
    ASSERT_EQ(f.layers.sample_offsets[p], p);
    ASSERT_EQ(f.layers.layer[p], 2u);
    ASSERT_EQ(f.layers.depth_m[p], 2.5f);
    ASSERT_EQ(f.layers.alpha[p], 1.0f);
    ASSERT_NEAR(f.layers.rgb[p * 3], f.linear.pixels[p * 3], 1e-6);
  }
  // The same wall behind the camera (z < 0) is not seen: identity pose looks along +Z.
  const scenes::Scene back = Wall(-2.5f);
  const PathTracer behind(back, o);
  const RenderedFrame b =
      behind.Render(SmallCamera(32, 24, 20.0), Eigen::Isometry3d::Identity(), 0);
  for (float d : b.depth_m.pixels)
    ASSERT_EQ(d, 0.0f);
  // Misses go to the farthest layer.
  EXPECT_EQ(b.layers.layer, std::vector<uint32_t>(b.layers.PixelCount(), 3));
}

TEST(PathTracer, TiltedPlaneMatchesAnalyticDepth) {
  // Plane through p0 with normal n, seen from a rotated and translated camera.
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()).toRotationMatrix() *
                  Eigen::AngleAxisd(-0.2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.4, 1.2, -0.5);
  const Eigen::Vector3d n_cam = Eigen::Vector3d(0.4, -0.3, -1.0).normalized();
  const Eigen::Vector3d p0_cam(0.1, 0.2, 3.0);
  const Eigen::Vector3d t1 = n_cam.unitOrthogonal(), t2 = n_cam.cross(t1);
  scenes::Scene s;
  s.name = "tilted";
  s.materials.push_back(Diffuse(0.5f, 1.0f));
  const Eigen::Vector3d c = p0_cam - 20 * t1 - 20 * t2;
  const auto w = [&](const Eigen::Vector3d& v) {
    return testing::ToWorld(pose, v.x(), v.y(), v.z());
  };
  const Vec3f origin = w(Eigen::Vector3d::Zero());
  AddQuad(&s, w(c), w(c + 40 * t1) - w(c), w(c + 40 * t2) - w(c), 0);
  RenderOptions o;
  o.spp = 1;
  const PathTracer tracer(s, o);
  const PinholeCamera cam = SmallCamera(40, 30, 25.0);
  const Image depth = tracer.Render(cam, pose, 0).depth_m;
  (void)origin;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const Eigen::Vector3d d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1.0);
      const double z = n_cam.dot(p0_cam) / n_cam.dot(d);
      ASSERT_NEAR(depth.At(x, y), z, 2e-5 * z) << x << "," << y;
    }
}

// A small square at a known camera-frame point in front of a far wall: its footprint's
// centroid is the point's projection u = fx X / Z + cx, v = fy Y / Z + cy.
TEST(PathTracer, ProjectionOfAPointMatchesTheRender) {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                  Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.3, -0.2, 0.1);
  const double X = 0.2, Y = -0.1, Z = 2.0, h = 0.045;
  scenes::Scene s;
  s.name = "square";
  s.materials.push_back(Diffuse(0.5f, 1.0f));
  const Vec3f a = testing::ToWorld(pose, X - h, Y + h, Z),
              b = testing::ToWorld(pose, X + h, Y + h, Z),
              d = testing::ToWorld(pose, X - h, Y - h, Z);
  AddQuad(&s, a, b - a, d - a, 0);
  // Far wall at camera z = 5 for fractional coverage at the square's edges.
  const Vec3f wa = testing::ToWorld(pose, -20, 20, 5), wb = testing::ToWorld(pose, 20, 20, 5),
              wd = testing::ToWorld(pose, -20, -20, 5);
  AddQuad(&s, wa, wb - wa, wd - wa, 0);
  RenderOptions o;
  o.spp = 16;
  o.layer_depths_m = {2.0, 5.0};
  const PathTracer tracer(s, o);
  const PinholeCamera cam = SmallCamera(64, 48, 100.0);
  const RenderedFrame f = tracer.Render(cam, pose, 0);
  const std::vector<float> shares = Shares(f.layers);
  double sx = 0, sy = 0, n = 0;
  bool fractional = false;
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const float depth = f.depth_m.At(x, y);
      if (std::fabs(depth - 2.0f) < 1e-4) {
        sx += x;
        sy += y;
        ++n;
      } else {
        ASSERT_NEAR(depth, 5.0f, 1e-4);
      }
      const size_t p = static_cast<size_t>(y) * cam.width + x;
      const float alpha_near = LayerShare(f.layers, shares, p, 0);
      ASSERT_NEAR(alpha_near + LayerShare(f.layers, shares, p, 1), 1.0f, 1e-6);
      if (alpha_near > 0.05f && alpha_near < 0.95f) fractional = true;
    }
  EXPECT_EQ(n, 16);  // 4 x 4 pixel centres inside the 4.5 px square.
  EXPECT_NEAR(sx / n, cam.fx * X / Z + cam.cx, 1e-9);
  EXPECT_NEAR(sy / n, cam.fy * Y / Z + cam.cy, 1e-9);
  EXPECT_TRUE(fractional);  // Edge pixels are partly covered, from the samples' own depths.
}

// A real room: each pixel holds exactly its occupied layers, near to far, with shares that are
// whole numbers of sub-pixel samples summing to 1; the farthest sample is opaque; the flattened
// deep image is the pixel radiance.
TEST(PathTracer, DeepLayersHoldTheOccupiedLayersSortedAndFlattenToTheImage) {
  const scenes::Scene s = scenes::MakeBuiltinScene("livingroom", 1);
  RenderOptions o;
  o.spp = 8;
  o.max_bounces = 2;
  o.layer_depths_m = LinspaceDepthsM(0.5, 6.0, 27);
  const PathTracer tracer(s, o);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  // Upright camera looking along world -Z across the room: R = diag(1, -1, -1).
  pose.linear() = Eigen::AngleAxisd(3.14159265, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.5, 1.4, 2.0);
  const RenderedFrame f = tracer.Render(SmallCamera(24, 18, 15.0), pose, 0);
  const DeepLayers& l = f.layers;
  CheckDeepLayers(l, "frame");  // Sorted near to far, A in (0, 1], finite.
  ASSERT_EQ(l.layer_depths_m, o.layer_depths_m);
  const std::vector<float> shares = Shares(l);
  std::vector<bool> used(27, false);
  size_t split = 0;
  for (size_t p = 0; p < l.PixelCount(); ++p) {
    const uint32_t begin = l.sample_offsets[p], end = l.sample_offsets[p + 1];
    ASSERT_GE(end - begin, 1u);
    ASSERT_EQ(l.alpha[end - 1], 1.0f);  // Nothing behind the farthest sample shows through.
    double sum = 0;
    for (uint32_t i = begin; i < end; ++i) {
      const double samples = shares[i] * o.spp;  // n_k: at least one sub-pixel sample.
      ASSERT_NEAR(samples, std::round(samples), 1e-4);
      ASSERT_GE(std::round(samples), 1.0);
      ASSERT_EQ(l.depth_m[i], static_cast<float>(o.layer_depths_m[l.layer[i]]));
      sum += shares[i];
      used[l.layer[i]] = true;
    }
    ASSERT_NEAR(sum, 1.0, 1e-6);
    split += end - begin > 1;
  }
  const Image flat = FlattenDeepLayers(l);
  for (size_t i = 0; i < flat.pixels.size(); ++i)
    ASSERT_NEAR(flat.pixels[i], f.linear.pixels[i], 1e-5 * (1 + f.linear.pixels[i]));
  EXPECT_GE(std::count(used.begin(), used.end(), true), 5);  // A real room spans many layers.
  EXPECT_GT(split, 0u);  // Occlusion edges split pixels between layers.
}

TEST(PathTracer, SameSeedGivesIdenticalBytesForOneAndTwoThreads) {
  const scenes::Scene s = scenes::MakeBuiltinScene("corridor", 1);
  RenderOptions o;
  o.spp = 4;
  o.layer_depths_m = {0.5, 1.0, 2.0, 4.0, 8.0};
  o.tile_px = 8;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(3.14159265, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.0, 1.5, -6.0);
  o.threads = 1;
  const PathTracer one(s, o);
  const RenderedFrame a = one.Render(SmallCamera(32, 24, 20.0), pose, 3);
  o.threads = 2;
  const PathTracer two(s, o);
  const RenderedFrame b = two.Render(SmallCamera(32, 24, 20.0), pose, 3);
  ASSERT_EQ(a.linear.pixels.size(), b.linear.pixels.size());
  EXPECT_EQ(
      0, std::memcmp(a.linear.pixels.data(), b.linear.pixels.data(), a.linear.pixels.size() * 4));
  EXPECT_EQ(a.layers.sample_offsets, b.layers.sample_offsets);
  EXPECT_EQ(a.layers.layer, b.layers.layer);
  EXPECT_EQ(0, std::memcmp(a.layers.rgb.data(), b.layers.rgb.data(), a.layers.rgb.size() * 4));
  EXPECT_EQ(0,
            std::memcmp(a.layers.alpha.data(), b.layers.alpha.data(), a.layers.alpha.size() * 4));
  EXPECT_EQ(0, std::memcmp(a.depth_m.pixels.data(), b.depth_m.pixels.data(),
                           a.depth_m.pixels.size() * 4));
  EXPECT_GT(Mean(a.linear), 0.01);
  // Another frame index or seed gives other noise.
  const RenderedFrame c = two.Render(SmallCamera(32, 24, 20.0), pose, 4);
  EXPECT_NE(
      0, std::memcmp(a.linear.pixels.data(), c.linear.pixels.data(), a.linear.pixels.size() * 4));
}

// RMSE against a 1024-spp reference falls about as spp^-1/2.
TEST(PathTracer, RmseFallsAboutAsOneOverSqrtSpp) {
  scenes::Scene s;
  s.name = "lit box";
  s.materials.push_back(Diffuse(0.6f));
  s.materials.push_back(Diffuse(0.0f, 5.0f, false));
  AddInwardCube(&s, 1.0f, 0);
  AddQuad(&s, {-0.3f, 0.99f, -0.3f}, {0.6f, 0, 0}, {0, 0, 0.6f}, 1);  // Faces down.
  RenderOptions o;
  o.max_bounces = 6;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = Eigen::Vector3d(0, -0.3, -0.5);
  const PinholeCamera cam = SmallCamera(8, 8, 5.0);
  o.spp = 1024;
  o.seed = 99;
  const Image ref = PathTracer(s, o).Render(cam, pose, 0).linear;
  const auto rmse = [&](int spp) {
    double e = 0;
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      o.spp = spp;
      o.seed = seed;
      const Image img = PathTracer(s, o).Render(cam, pose, 0).linear;
      for (size_t i = 0; i < img.pixels.size(); ++i)
        e += std::pow(img.pixels[i] - ref.pixels[i], 2);
    }
    return std::sqrt(e / (4 * ref.pixels.size()));
  };
  const double r4 = rmse(4), r64 = rmse(64);
  const double slope = std::log(r64 / r4) / std::log(16.0);
  EXPECT_LT(slope, -0.35) << r4 << " " << r64;
  EXPECT_GT(slope, -1.0) << r4 << " " << r64;
}

TEST(PathTracer, NearestLayerUsesInverseDepth) {
  const std::vector<double> d = {1.0, 2.0, 4.0};
  EXPECT_EQ(NearestLayerInInverseDepth(0.2, d), 0);
  EXPECT_EQ(NearestLayerInInverseDepth(1.3, d), 0);  // 1/1.3 = 0.77: nearer 1.0 than 0.5.
  EXPECT_EQ(NearestLayerInInverseDepth(1.4, d), 1);  // 1/1.4 = 0.71.
  EXPECT_EQ(NearestLayerInInverseDepth(2.6, d), 1);  // 0.385 vs 0.5 / 0.25.
  EXPECT_EQ(NearestLayerInInverseDepth(2.8, d), 2);
  EXPECT_EQ(NearestLayerInInverseDepth(100.0, d), 2);
}

// The palette-coded copy of an 8-bit texture samples exactly (bit for bit) like the float
// texture, for every wrap mode and nearest lookup; a texture with more than 256 values per
// channel is sampled through the float texels.
TEST(CompactTexture, SamplesBitForBitLikeTexture) {
  for (int levels : {200, 4000}) {
    scenes::Texture t;
    t.width = 40;
    t.height = 30;
    uint32_t state = 12345;
    for (int i = 0; i < t.width * t.height * 4; ++i) {
      state = state * 1664525u + 1013904223u;
      t.texels.push_back(static_cast<float>((state >> 8) % levels) / (levels - 1) * 0.9f);
    }
    for (scenes::Wrap w : {scenes::Wrap::kRepeat, scenes::Wrap::kClamp, scenes::Wrap::kMirror})
      for (bool nearest : {false, true}) {
        t.wrap_s = w;
        t.wrap_t = scenes::Wrap::kRepeat;
        t.nearest = nearest;
        const CompactTexture c(t);
        for (int k = 0; k < 500; ++k) {
          const scenes::Vec2f uv = {-2.0f + 0.0123f * k, 3.0f - 0.0071f * k};
          const auto want = t.Sample(uv);
          const Vec3f got = c.SampleRgb(uv);
          for (int ch = 0; ch < 3; ++ch) {
            const float g = got[ch], e = want[ch];
            ASSERT_EQ(std::memcmp(&g, &e, sizeof(float)), 0)
                << "levels " << levels << " uv " << uv.x << " " << uv.y << " channel " << ch;
          }
        }
      }
  }
}

}  // namespace
}  // namespace codedvo::renderer
