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

// The pdf of EvalBsdf integrates over the hemisphere to the fraction of SampleBsdf's samples that
// it does not reject (GGX reflections can fall below the surface), and SampleBsdf's weight
// f cos / pdf averages to the directional albedo, the integral of f cos.
TEST(Bsdf, PdfIntegratesToOneAndSamplesAreConsistent) {
  SurfacePoint sp;
  sp.base_color = {0.8f, 0.5f, 0.2f};
  sp.metallic = 0.3f;
  sp.alpha = 0.25f;
  const Vec3f wo = scenes::Normalize({0.4f, 0.1f, 0.9f});
  const int n = 512;
  double pdf_sum = 0.0, f_cos_sum = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      // Uniform hemisphere by (cos theta, phi) cells: solid angle 2 pi / n^2 each.
      const float z = (i + 0.5f) / n, r = std::sqrt(1.0f - z * z);
      const float phi = 2.0f * kPi * (j + 0.5f) / n;
      float pdf;
      const Vec3f f = EvalBsdf(sp, wo, {r * std::cos(phi), r * std::sin(phi), z}, &pdf);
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
    if (SampleBsdf(sp, wo, u1, u2, u_lobe, &wi, &f, &pdf))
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
