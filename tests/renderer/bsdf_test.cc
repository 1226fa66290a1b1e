// Scattering functions: the trig-free sin/cos, and the BSDF's pdf and sampling weights.
#include "renderer/bsdf.h"

#include <gtest/gtest.h>

#include <cmath>

namespace codedvo::renderer {
namespace {

TEST(Bsdf, SinCos2PiMatchesLibm) {
  double worst = 0.0;
  for (int i = 0; i <= 100000; ++i) {
    const float u = i / 100000.0f;
    float s, c;
    SinCos2Pi(u, &s, &c);
    const double phi = 2.0 * M_PI * u;
    worst = std::fmax(worst, std::fabs(s - std::sin(phi)));
    worst = std::fmax(worst, std::fabs(c - std::cos(phi)));
  }
  EXPECT_LT(worst, 2e-7);
  float s, c;
  SinCos2Pi(0.25f, &s, &c);
  EXPECT_NEAR(s, 1.0f, 1e-7);
  EXPECT_NEAR(c, 0.0f, 1e-7);
}

// Bsdf::Eval against the textbook form (Walter et al. 2007, eqs. 33-34; glTF 2.0 appendix B):
// f = F D G1(wo) G1(wi) / (4 cos_o cos_i) + (1 - F) (1 - metallic) base / pi, and the pdf
// p_spec G1(wo) D / (4 cos_o) + (1 - p_spec) cos_i / pi with p_spec = 0.1 + 0.9 metallic.
TEST(Bsdf, EvalMatchesTheTextbookForm) {
  SurfacePoint sp;
  sp.base_color = {0.9f, 0.4f, 0.1f};
  sp.metallic = 0.6f;
  sp.alpha = 0.3f;
  const float a2 = sp.alpha * sp.alpha;
  const auto d_ggx = [&](float c) {
    const float d = c * c * (a2 - 1) + 1;
    return a2 / (kPi * d * d);
  };
  const auto g1 = [&](float c) { return 2 * c / (c + std::sqrt(a2 + (1 - a2) * c * c)); };
  const Vec3f wo = scenes::Normalize({-0.3f, 0.2f, 0.7f});
  const Bsdf bsdf(sp, wo);
  for (const Vec3f wi_raw :
       {Vec3f{0.3f, -0.2f, 0.7f}, Vec3f{0.0f, 0.0f, 1.0f}, Vec3f{0.8f, 0.5f, 0.1f}}) {
    const Vec3f wi = scenes::Normalize(wi_raw);
    const Vec3f h = scenes::Normalize(wo + wi);
    const float c = 1 - scenes::Dot(wo, h), fresnel_weight = c * c * c * c * c;
    const float p_spec = 0.1f + 0.9f * sp.metallic;
    float pdf;
    const Vec3f f = bsdf.Eval(wi, &pdf);
    EXPECT_NEAR(pdf, p_spec * g1(wo.z) * d_ggx(h.z) / (4 * wo.z) + (1 - p_spec) * wi.z / kPi,
                1e-5f * pdf);
    for (int ch = 0; ch < 3; ++ch) {
      const float f0 = 0.04f * (1 - sp.metallic) + sp.base_color[ch] * sp.metallic;
      const float fr = f0 + (1 - f0) * fresnel_weight;
      const float expected = fr * d_ggx(h.z) * g1(wo.z) * g1(wi.z) / (4 * wo.z * wi.z) +
                             (1 - fr) * (1 - sp.metallic) * sp.base_color[ch] / kPi;
      EXPECT_NEAR(f[ch], expected, 1e-5f * expected) << ch;
    }
  }
  float pdf;
  EXPECT_EQ(bsdf.Eval({0.1f, 0.1f, -0.5f}, &pdf).y, 0.0f);  // Below the surface.
  EXPECT_EQ(pdf, 0.0f);
}

// The pdf of Bsdf::Eval integrates over the hemisphere to the fraction of Bsdf::Sample's samples
// that it does not reject (GGX reflections can fall below the surface), and Bsdf::Sample's weight
// f cos / pdf averages to the directional albedo, the integral of f cos.
TEST(Bsdf, PdfIntegratesToOneAndSamplesAreConsistent) {
  SurfacePoint sp;
  sp.base_color = {0.8f, 0.5f, 0.2f};
  sp.metallic = 0.3f;
  sp.alpha = 0.25f;
  const Vec3f wo = scenes::Normalize({0.4f, 0.1f, 0.9f});
  const Bsdf bsdf(sp, wo);
  const int n = 512;
  double pdf_sum = 0.0, f_cos_sum = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      // Uniform hemisphere by (cos theta, phi) cells: solid angle 2 pi / n^2 each.
      const float z = (i + 0.5f) / n, r = std::sqrt(1.0f - z * z);
      const float phi = 2.0f * kPi * (j + 0.5f) / n;
      float pdf;
      const Vec3f f = bsdf.Eval({r * std::cos(phi), r * std::sin(phi), z}, &pdf);
      pdf_sum += pdf;
      f_cos_sum += f.y * z;
    }
  const double cell = 2.0 * M_PI / (static_cast<double>(n) * n);
  const double albedo = f_cos_sum * cell;  // Green channel's directional albedo.
  EXPECT_GT(albedo, 0.3);
  EXPECT_LT(albedo, 1.0);
  double weight_sum = 0.0;
  int rejected = 0;
  const int samples = 1 << 18;
  for (int k = 0; k < samples; ++k) {
    const float u1 = (k + 0.5f) / samples;
    const float u2 = std::fmod(k * 0.6180339887f, 1.0f);
    const float u_lobe = std::fmod(k * 0.7548776662f, 1.0f);
    Vec3f wi, f;
    float pdf;
    if (bsdf.Sample(u1, u2, u_lobe, &wi, &f, &pdf))
      weight_sum += f.y * wi.z / pdf;
    else
      ++rejected;
  }
  EXPECT_GT(rejected, 0);
  EXPECT_NEAR(pdf_sum * cell, 1.0 - static_cast<double>(rejected) / samples, 0.003);
  EXPECT_NEAR(weight_sum / samples, albedo, 0.01 * albedo);
}

}  // namespace
}  // namespace codedvo::renderer

namespace codedvo::renderer {
namespace {

// int f(wo, wi) cos_i dwi by the midpoint rule on a (cos_i, phi) grid (f is smooth when rough).
float DirectionalAlbedo(const SurfacePoint& sp, float cos_o, int channel = 1) {
  const Vec3f wo = {std::sqrt(1 - cos_o * cos_o), 0.0f, cos_o};
  const Bsdf bsdf(sp, wo);
  constexpr int kN = 256;
  double sum = 0;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) {
      const float c = (i + 0.5f) / kN, phi = 2 * kPi * (j + 0.5f) / kN;
      const float s = std::sqrt(1 - c * c);
      float pdf;
      sum += bsdf.Eval({s * std::cos(phi), s * std::sin(phi), c}, &pdf)[channel] * c;
    }
  return static_cast<float>(sum * 2 * kPi / (kN * kN));
}

// 2 int albedo(mu) mu dmu: the albedo under a uniform sky.
float HemisphericalAlbedo(const SurfacePoint& sp) {
  constexpr int kN = 32;
  double sum = 0;
  for (int i = 0; i < kN; ++i) {
    const float mu = (i + 0.5f) / kN;
    sum += DirectionalAlbedo(sp, mu) * mu;
  }
  return static_cast<float>(2 * sum / kN);
}

SurfacePoint White(float roughness, float metallic, MaterialModel model) {
  SurfacePoint sp;
  sp.base_color = {1, 1, 1};
  sp.metallic = metallic;
  sp.roughness = roughness;
  sp.alpha = roughness * roughness;
  sp.model = model;
  return sp;
}

// The blender model against Principled v1's textbook form (bsdf.h's header comment).
TEST(Bsdf, BlenderModelIsPrincipledV1) {
  SurfacePoint sp = White(0.6f, 0.3f, MaterialModel::kBlender);
  sp.base_color = {0.9f, 0.4f, 0.1f};
  const float a2 = sp.alpha * sp.alpha;
  const Vec3f wo = scenes::Normalize({-0.3f, 0.2f, 0.7f});
  const Bsdf bsdf(sp, wo);
  const auto fresnel = [](float c) {  // Exact dielectric, eta 1.5.
    const float g = std::sqrt(1.5f * 1.5f - 1 + c * c);
    const float a = (g - c) / (g + c), b = (c * (g + c) - 1) / (c * (g - c) + 1);
    return 0.5f * a * a * (1 + b * b);
  };
  for (const Vec3f wi_raw : {Vec3f{0.3f, -0.2f, 0.7f}, Vec3f{0.8f, 0.5f, 0.1f}}) {
    const Vec3f wi = scenes::Normalize(wi_raw);
    const Vec3f h = scenes::Normalize(wo + wi);
    const float cd = scenes::Dot(wi, h);
    const float d = h.z * h.z * (a2 - 1) + 1, dggx = a2 / (kPi * d * d);
    const auto g1 = [&](float c) { return 2 * c / (c + std::sqrt(a2 + (1 - a2) * c * c)); };
    const float fd90 = 0.5f + 2 * sp.roughness * cd * cd;
    const float burley =
        (1 + (fd90 - 1) * std::pow(1 - wi.z, 5.0f)) * (1 + (fd90 - 1) * std::pow(1 - wo.z, 5.0f));
    const float w = (fresnel(cd) - 0.04f) / 0.96f;
    float pdf;
    const Vec3f f = bsdf.Eval(wi, &pdf);
    for (int ch = 0; ch < 3; ++ch) {
      const float f0 = 0.04f * (1 - sp.metallic) + sp.base_color[ch] * sp.metallic;
      const float expected = (f0 + (1 - f0) * w) * dggx * g1(wo.z) * g1(wi.z) / (4 * wo.z * wi.z) +
                             (1 - sp.metallic) * sp.base_color[ch] / kPi * burley;
      EXPECT_NEAR(f[ch], expected, 1e-5f * expected) << ch;
    }
  }
}

// Cycles' bump shadowing term for an interpolated normal tilted 30 degrees from the mapped one:
// g = (n_s . wi) / (wi.z n_s.z), G = -g^3 + g^2 + g below 1. Hand values: wi = +z gives g = 1;
// wi = (-0.5, 0, 0.866) gives g = 0.5 / 0.75 = 2/3, G = 0.81481; wi at 60 degrees the other way,
// where the surface does not face it, gives 0.
TEST(Bsdf, BumpShadowingTermHandValues) {
  const Vec3f n_s = {0.5f, 0.0f, 0.8660254f};
  EXPECT_FLOAT_EQ(BumpShadowing(n_s, {0, 0, 1}), 1.0f);
  EXPECT_NEAR(BumpShadowing(n_s, {-0.5f, 0, 0.8660254f}), 0.814815f, 1e-5f);
  EXPECT_NEAR(BumpShadowing(n_s, {-0.8660254f, 0, 0.5f}), 0.0f, 1e-6f);
  EXPECT_FLOAT_EQ(BumpShadowing(n_s, {0.8660254f, 0, 0.5f}), 1.0f);  // g > 1: no shadowing.
}

// The blender model scales its diffuse term (only) by the bump shadowing term.
TEST(Bsdf, BlenderDiffuseGetsTheBumpShadowingTerm) {
  SurfacePoint sp = White(1.0f, 0.0f, MaterialModel::kBlender);
  const Vec3f wo = {0, 0, 1}, wi = scenes::Normalize({-0.5f, 0, 0.8660254f});
  float pdf;
  const Vec3f plain = Bsdf(sp, wo).Eval(wi, &pdf);
  sp.bump_shadowing = true;
  sp.shadowing_normal = {0.5f, 0.0f, 0.8660254f};
  const Vec3f shadowed = Bsdf(sp, wo).Eval(wi, &pdf);
  sp.base_color = {0, 0, 0};  // The specular term alone (F0 = 0.04 whatever the base colour).
  const Vec3f specular = Bsdf(sp, wo).Eval(wi, &pdf);
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(shadowed[c] - specular[c], 0.814815f * (plain[c] - specular[c]), 1e-5f);
}

// Issue 10's measurement: "white" (Blender's default base colour, 0.8) at roughness 1 reflects
// 0.78 per bounce under the glTF specification's BRDF and 0.87 in Blender's Principled v1.
TEST(Bsdf, WhiteRoughDielectricAlbedoOfBothModels) {
  const GgxAlbedoTable table;
  SurfacePoint gltf = White(1.0f, 0.0f, MaterialModel::kGltf);
  gltf.base_color = {0.8f, 0.8f, 0.8f};
  gltf.albedo_table = &table;
  SurfacePoint blender = White(1.0f, 0.0f, MaterialModel::kBlender);
  blender.base_color = gltf.base_color;
  const float a_gltf = HemisphericalAlbedo(gltf);
  const float a_blender = HemisphericalAlbedo(blender);
  EXPECT_NEAR(a_gltf, 0.78f, 0.015f);
  EXPECT_NEAR(a_blender, 0.87f, 0.015f);
}

// Kulla-Conty: a white rough metal reflects all light from every direction (within the
// table's quadrature); without the compensation single scattering loses up to a fifth.
TEST(Bsdf, EnergyCompensationKeepsAWhiteRoughMetalWhite) {
  const GgxAlbedoTable table;
  for (float roughness : {0.5f, 1.0f}) {
    SurfacePoint sp = White(roughness, 1.0f, MaterialModel::kGltf);
    const float lossy = DirectionalAlbedo(sp, 0.5f);
    sp.albedo_table = &table;
    for (float cos_o : {0.1f, 0.5f, 1.0f})
      EXPECT_NEAR(DirectionalAlbedo(sp, cos_o), 1.0f, 0.01f) << roughness << " " << cos_o;
    EXPECT_LT(lossy, roughness == 1.0f ? 0.85f : 0.97f) << roughness;
    EXPECT_NEAR(table.Albedo(0.5f, roughness), lossy, 0.01f);  // The table is the lossy albedo.
  }
}

}  // namespace
}  // namespace codedvo::renderer
