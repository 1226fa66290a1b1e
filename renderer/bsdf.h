// Surface scattering for glTF metallic-roughness (glTF 2.0 spec, appendix B): a Lambert lobe
// weighted by (1 - metallic)(1 - F) plus a GGX microfacet lobe (Walter et al., EGSR 2007, eqs.
// 33-34) with separable Smith masking G = G1(wo) G1(wi) and Schlick Fresnel with
// F0 = mix(0.04, base_colour, metallic). The GGX lobe is sampled from its visible normals
// (Heitz, JCGT 7(4) 2018), pdf(wi) = G1(wo) D(h) / (4 cos_o). All vectors are in a local frame
// with the shading normal along +z.
#pragma once

#include <cmath>

#include "scenes/vec.h"

namespace codedvo::renderer {

using scenes::Vec3f;
constexpr float kPi = 3.14159265358979f;

struct SurfacePoint {
  Vec3f base_color;           // Linear base colour (factor x texture).
  float metallic = 0.0f;      // [0, 1].
  float alpha = 1.0f;         // GGX alpha = roughness^2, clamped away from 0.
  bool diffuse_only = false;  // Pure Lambert with albedo base_color (validation renders).

  // Probability of sampling the specular lobe.
  float SpecularProbability() const { return diffuse_only ? 0.0f : 0.1f + 0.9f * metallic; }
};

inline float GgxD(float cos_h, float alpha) {
  const float a2 = alpha * alpha;
  const float d = cos_h * cos_h * (a2 - 1.0f) + 1.0f;
  return a2 / (kPi * d * d);
}

inline float SmithG1(float cos_v, float alpha) {
  const float a2 = alpha * alpha;
  return 2.0f * cos_v / (cos_v + std::sqrt(a2 + (1.0f - a2) * cos_v * cos_v));
}

inline Vec3f Schlick(Vec3f f0, float cos_d) {
  const float c = 1.0f - std::fmax(cos_d, 0.0f);
  const float c2 = c * c;
  const float m = c2 * c2 * c;
  return f0 + (Vec3f{1, 1, 1} - f0) * m;
}

// BSDF value f(wo, wi) (without the cosine) and the sampling pdf of wi (solid angle).
inline Vec3f EvalBsdf(const SurfacePoint& s, Vec3f wo, Vec3f wi, float* pdf) {
  *pdf = 0.0f;
  if (wo.z <= 0.0f || wi.z <= 0.0f) return {};
  const float p_spec = s.SpecularProbability();
  const float pdf_diffuse = wi.z / kPi;
  if (s.diffuse_only) {
    *pdf = pdf_diffuse;
    return s.base_color / kPi;
  }
  const Vec3f h = scenes::Normalize(wo + wi);
  const float cos_d = scenes::Dot(wo, h);
  const Vec3f f0 = Vec3f{0.04f, 0.04f, 0.04f} * (1.0f - s.metallic) + s.base_color * s.metallic;
  const Vec3f F = Schlick(f0, cos_d);
  const float D = GgxD(h.z, s.alpha);
  const float g1o = SmithG1(wo.z, s.alpha);
  const float G = g1o * SmithG1(wi.z, s.alpha);
  const Vec3f spec = F * (D * G / (4.0f * wo.z * wi.z));
  const Vec3f diffuse = (Vec3f{1, 1, 1} - F) * s.base_color * ((1.0f - s.metallic) / kPi);
  *pdf = p_spec * g1o * D / (4.0f * wo.z) + (1.0f - p_spec) * pdf_diffuse;
  return spec + diffuse;
}

// Samples a GGX visible normal for view wo (Heitz 2018, listing 1).
inline Vec3f SampleGgxVisibleNormal(Vec3f wo, float alpha, float u1, float u2) {
  const Vec3f vh = scenes::Normalize({alpha * wo.x, alpha * wo.y, wo.z});
  const float len2 = vh.x * vh.x + vh.y * vh.y;
  const Vec3f t1 = len2 > 0.0f ? Vec3f{-vh.y, vh.x, 0.0f} / std::sqrt(len2) : Vec3f{1, 0, 0};
  const Vec3f t2 = scenes::Cross(vh, t1);
  const float r = std::sqrt(u1), phi = 2.0f * kPi * u2;
  const float p1 = r * std::cos(phi);
  float p2 = r * std::sin(phi);
  const float s = 0.5f * (1.0f + vh.z);
  p2 = (1.0f - s) * std::sqrt(std::fmax(0.0f, 1.0f - p1 * p1)) + s * p2;
  const Vec3f nh = t1 * p1 + t2 * p2 + vh * std::sqrt(std::fmax(0.0f, 1.0f - p1 * p1 - p2 * p2));
  return scenes::Normalize({alpha * nh.x, alpha * nh.y, std::fmax(1e-6f, nh.z)});
}

// Samples wi; returns false if the sample is below the surface. *f and *pdf as EvalBsdf.
inline bool SampleBsdf(const SurfacePoint& s, Vec3f wo, float u1, float u2, float u_lobe, Vec3f* wi,
                       Vec3f* f, float* pdf) {
  if (wo.z <= 0.0f) return false;
  if (u_lobe < s.SpecularProbability()) {
    const Vec3f h = SampleGgxVisibleNormal(wo, s.alpha, u1, u2);
    *wi = h * (2.0f * scenes::Dot(wo, h)) - wo;
  } else {
    const float r = std::sqrt(u1), phi = 2.0f * kPi * u2;
    *wi = {r * std::cos(phi), r * std::sin(phi), std::sqrt(std::fmax(0.0f, 1.0f - u1))};
  }
  if (wi->z <= 0.0f) return false;
  *f = EvalBsdf(s, wo, *wi, pdf);
  return *pdf > 0.0f;
}

}  // namespace codedvo::renderer
