// Surface scattering of glTF metallic-roughness materials, in two models. Both have a GGX
// microfacet lobe (Walter et al., EGSR 2007, eqs. 33-34) with separable Smith masking
// G = G1(wo) G1(wi), sampled from its visible normals (Heitz, JCGT 7(4) 2018), pdf(wi) =
// G1(wo) D(h) / (4 cos_o), and F0 = mix(0.04, base_colour, metallic). With cos_d = wi.h:
//
// gltf (the glTF 2.0 specification, appendix B):
//   f = F_s f_ggx + (1 - F_s) (1 - metallic) base / pi + f_ms,
//   F_s = F0 + (1 - F0) (1 - cos_d)^5 (Schlick), f_ms Kulla-Conty's multiple-scattering lobe
//   (renderer/ggx_albedo.h), which a white rough metal needs to reflect all light.
// blender (what Blender's glTF importer builds: Principled BSDF v1 with specular 0.5, as Cycles
// 3.4 evaluates it; Burley, "Physically Based Shading at Disney", SIGGRAPH 2012, section 5.3):
//   f = F_p f_ggx + (1 - metallic) base / pi (1 + (F_D90 - 1) F_L) (1 + (F_D90 - 1) F_V),
//   F_D90 = 0.5 + 2 roughness cos_d^2, F_L = (1 - cos_i)^5, F_V = (1 - cos_o)^5 (retro-reflection,
//   no (1 - F) on the diffuse), F_p = F0 + (1 - F0) (F_eta(cos_d) - F_eta(1)) / (1 - F_eta(1)) with
//   F_eta the exact dielectric Fresnel of eta = 1.5 (Walter et al. 2007, eq. 22): Cycles'
//   interpolated principled Fresnel, eta = 2 / (1 - sqrt(0.08 specular)) - 1. Where the shading
//   normal was normal-mapped or bent (renderer/shading_normal.h), the diffuse term is multiplied by
//   Cycles' bump shadowing term (BumpShadowing below).
// All vectors are in a local frame with the shading normal along +z.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/enum_names.h"
#include "renderer/ggx_albedo.h"
#include "scenes/vec.h"

namespace codedvo::renderer {

using scenes::Vec3f;
constexpr float kPi = 3.14159265358979f;

// max(a, b) and min(a, b) as single instructions (std::fmax and std::fmin are libm calls here).
// Equal to std::fmax / std::fmin whenever b is not NaN; with a NaN a they return b, as those do.
inline float MaxF(float a, float b) {
  return a > b ? a : b;
}
inline float MinF(float a, float b) {
  return a < b ? a : b;
}

// sin and cos of 2 pi u for u in [0, 1], without libm: the angle is reduced to a quadrant
// q pi/2 plus a in [-pi/4, pi/4], where Taylor polynomials of degree 9 (sin) and 8 (cos) are
// within 2e-9 and 2.5e-8 of sin a and cos a, so float rounding dominates (1e-7 against libm).
// Sampling only needs phi uniform, and glibc's sincosf took ~5% of a bounce.
inline void SinCos2Pi(float u, float* sin_out, float* cos_out) {
  const float quarters = u * 4.0f;  // Exact, as is quarters - qf below.
  const float qf = std::floor(quarters + 0.5f);
  const float a = (quarters - qf) * (0.5f * kPi);
  const float a2 = a * a;
  const float sa =
      a *
      (1.0f + a2 * (-1.0f / 6 + a2 * (1.0f / 120 + a2 * (-1.0f / 5040 + a2 * (1.0f / 362880)))));
  const float ca =
      1.0f + a2 * (-0.5f + a2 * (1.0f / 24 + a2 * (-1.0f / 720 + a2 * (1.0f / 40320))));
  // Quadrant q: (sin, cos) = (sa, ca), (ca, -sa), (-sa, -ca), (-ca, sa), chosen by bit masks
  // because q is random per sample and a branch on it mispredicts.
  const uint32_t q = static_cast<uint32_t>(static_cast<int>(qf));
  const uint32_t swap = 0u - (q & 1u);
  const uint32_t sin_sign = (q & 2u) << 30, cos_sign = ((q + 1u) & 2u) << 30;
  uint32_t sb, cb;
  std::memcpy(&sb, &sa, 4);
  std::memcpy(&cb, &ca, 4);
  const uint32_t sin_bits = ((sb & ~swap) | (cb & swap)) ^ sin_sign;
  const uint32_t cos_bits = ((cb & ~swap) | (sb & swap)) ^ cos_sign;
  std::memcpy(sin_out, &sin_bits, 4);
  std::memcpy(cos_out, &cos_bits, 4);
}

// Orthonormal basis (t, b) completing unit n (Duff et al., "Building an Orthonormal Basis,
// Revisited", JCGT 6(1) 2017).
inline void Basis(Vec3f n, Vec3f* t, Vec3f* b) {
  const float sign = std::copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float bb = n.x * n.y * a;
  *t = {1.0f + sign * n.x * n.x * a, sign * bb, -sign * n.x};
  *b = {bb, sign + n.y * n.y * a, -n.y};
}

// Cosine-weighted direction about unit n from (u, v) in [0, 1)^2 (Malley's method: a uniform
// point on the unit disk lifted to the hemisphere); density cos(w, n) / pi.
inline Vec3f CosineAbout(Vec3f n, float u, float v) {
  const float r = std::sqrt(u), z = std::sqrt(MaxF(0.0f, 1.0f - u));
  float sin_phi, cos_phi;
  SinCos2Pi(v, &sin_phi, &cos_phi);
  Vec3f t, b;
  Basis(n, &t, &b);
  return t * (r * cos_phi) + b * (r * sin_phi) + n * z;
}

enum class MaterialModel { kGltf, kBlender };
inline constexpr EnumEntry<MaterialModel> kMaterialModelNames[] = {
    {MaterialModel::kGltf, "gltf"}, {MaterialModel::kBlender, "blender"}};

struct SurfacePoint {
  Vec3f base_color;        // Linear base colour (factor x texture).
  float metallic = 0.0f;   // [0, 1].
  float alpha = 1.0f;      // GGX alpha = roughness^2, clamped away from 0.
  float roughness = 1.0f;  // Perceptual roughness (Burley's F_D90), sqrt(alpha).
  MaterialModel model = MaterialModel::kGltf;
  const GgxAlbedoTable* albedo_table = nullptr;  // gltf: energy compensation; null: none.
  bool diffuse_only = false;    // Pure Lambert with albedo base_color (validation renders).
  bool bump_shadowing = false;  // blender: the shading normal was mapped or bent, so the
  Vec3f shadowing_normal;       // diffuse term gets BumpShadowing of this interpolated normal
                                // (local frame).

  // Probability of sampling the specular lobe.
  float SpecularProbability() const { return diffuse_only ? 0.0f : 0.1f + 0.9f * metallic; }
};

// Smith G1(v) / cos_v for GGX, Lambda(v) below (Walter et al. 2007, eq. 34 over cos_v), with
// a2 = alpha^2.
inline float SmithG1OverCos(float cos_v, float a2) {
  return 2.0f / (cos_v + std::sqrt(a2 + (1.0f - a2) * cos_v * cos_v));
}

// Fresnel reflectance of a dielectric of relative index eta for cosine c (unpolarised; Walter
// et al. 2007, eq. 22); 1 under total internal reflection.
inline float DielectricFresnel(float c, float eta) {
  const float g2 = eta * eta - 1.0f + c * c;
  if (g2 <= 0.0f) return 1.0f;
  const float g = std::sqrt(g2);
  const float a = (g - c) / (g + c);
  const float b = (c * (g + c) - 1.0f) / (c * (g - c) + 1.0f);
  return 0.5f * a * a * (1.0f + b * b);
}

// Principled v1's Fresnel: f0 blended to 1 as the eta = 1.5 dielectric's rises from its normal
// value (see the header comment).
inline Vec3f PrincipledFresnel(Vec3f f0, float cos_d) {
  constexpr float kEta = 1.5f, kNormal = 0.04f;  // DielectricFresnel(1, 1.5) = 0.04.
  const float w = (DielectricFresnel(MaxF(cos_d, 0.0f), kEta) - kNormal) / (1.0f - kNormal);
  return f0 + (Vec3f{1, 1, 1} - f0) * MaxF(w, 0.0f);
}

inline Vec3f Schlick(Vec3f f0, float cos_d) {
  const float c = 1.0f - MaxF(cos_d, 0.0f);
  const float c2 = c * c;
  const float m = c2 * c2 * c;
  return f0 + (Vec3f{1, 1, 1} - f0) * m;
}

// The bump shadowing term of a diffuse lobe whose normal N = +z was mapped or bent away from the
// interpolated normal n_s (local frame), for light direction wi (Chiang, Li, Burley, "Taming
// the Shadow Terminator", SIGGRAPH 2019 talks; Cycles' bump_shadowing_term, which Cycles 3.4
// applies to every diffuse closure, so the blender model does too):
//   g = (n_s . wi) / ((N . wi)(n_s . N)),  G = 1 for g >= 1, -g^3 + g^2 + g on [0, 1), 0 below.
// It darkens light arriving where the mapped normal faces it but the surface does not.
inline float BumpShadowing(Vec3f n_s, Vec3f wi) {
  const float den = wi.z * n_s.z;
  if (!(den > 0.0f)) return 0.0f;
  const float g = (n_s.x * wi.x + n_s.y * wi.y + n_s.z * wi.z) / den;
  if (g >= 1.0f) return 1.0f;
  if (g < 0.0f) return 0.0f;
  const float g2 = g * g;
  return -g2 * g + g2 + g;
}

// Samples a GGX visible normal for view wo (Heitz 2018, listing 1).
inline Vec3f SampleGgxVisibleNormal(Vec3f wo, float alpha, float u1, float u2) {
  const Vec3f vh = scenes::Normalize({alpha * wo.x, alpha * wo.y, wo.z});
  const float len2 = vh.x * vh.x + vh.y * vh.y;
  const Vec3f t1 = len2 > 0.0f ? Vec3f{-vh.y, vh.x, 0.0f} / std::sqrt(len2) : Vec3f{1, 0, 0};
  const Vec3f t2 = scenes::Cross(vh, t1);
  const float r = std::sqrt(u1);
  float sin_phi, cos_phi;
  SinCos2Pi(u2, &sin_phi, &cos_phi);
  const float p1 = r * cos_phi;
  float p2 = r * sin_phi;
  const float s = 0.5f * (1.0f + vh.z);
  p2 = (1.0f - s) * std::sqrt(MaxF(1.0f - p1 * p1, 0.0f)) + s * p2;
  const Vec3f nh = t1 * p1 + t2 * p2 + vh * std::sqrt(MaxF(1.0f - p1 * p1 - p2 * p2, 0.0f));
  return scenes::Normalize({alpha * nh.x, alpha * nh.y, MaxF(nh.z, 1e-6f)});
}

// The BSDF of one surface point seen from wo (local frame, wo.z > 0 for a valid one), with
// everything that depends on wo alone computed once: each path vertex evaluates it twice (light
// sample and BSDF sample). With Lambda(v) = G1(v) / cos_v the specular lobe is
// f = F D Lambda(wo) Lambda(wi) / 4 and its pdf p_spec D Lambda(wo) / 4.
class Bsdf {
 public:
  Bsdf(const SurfacePoint& s, Vec3f wo)
      : s_(s),
        wo_(wo),
        valid_(wo.z > 0.0f),
        p_spec_(s.SpecularProbability()),
        a2_(s.alpha * s.alpha),
        lambda_o_(valid_ ? SmithG1OverCos(wo.z, a2_) : 0.0f),
        f0_(Vec3f{0.04f, 0.04f, 0.04f} * (1.0f - s.metallic) + s.base_color * s.metallic),
        diffuse_(s.base_color * ((1.0f - s.metallic) / kPi)) {
    if (valid_ && s.model == MaterialModel::kGltf && s.albedo_table && !s.diffuse_only)
      SetUpCompensation();
  }

  // f(wo, wi) (without the cosine) and the sampling pdf of wi (solid angle).
  Vec3f Eval(Vec3f wi, float* pdf) const {
    *pdf = 0.0f;
    if (!valid_ || wi.z <= 0.0f) return {};
    const float pdf_diffuse = wi.z * (1.0f / kPi);
    if (s_.diffuse_only) {
      *pdf = pdf_diffuse;
      return s_.base_color * (1.0f / kPi);
    }
    const Vec3f h = scenes::Normalize(wo_ + wi);
    const float d = h.z * h.z * (a2_ - 1.0f) + 1.0f;
    const float quarter_d_lambda_o = a2_ * lambda_o_ / (4.0f * kPi * d * d);  // D Lambda_o / 4.
    *pdf = p_spec_ * quarter_d_lambda_o + (1.0f - p_spec_) * pdf_diffuse;
    const float cos_d = scenes::Dot(wo_, h);
    const float specular = quarter_d_lambda_o * SmithG1OverCos(wi.z, a2_);
    if (s_.model == MaterialModel::kBlender) {
      const float fl = Pow5(1.0f - wi.z), fv = Pow5(1.0f - wo_.z);
      const float fd90 = 0.5f + 2.0f * s_.roughness * cos_d * cos_d;
      float burley = (1.0f + (fd90 - 1.0f) * fl) * (1.0f + (fd90 - 1.0f) * fv);
      if (s_.bump_shadowing) burley *= BumpShadowing(s_.shadowing_normal, wi);
      return PrincipledFresnel(f0_, cos_d) * specular + diffuse_ * burley;
    }
    const Vec3f F = Schlick(f0_, cos_d);
    Vec3f f = F * specular + (Vec3f{1, 1, 1} - F) * diffuse_;
    if (compensate_) f += ms_ * (1.0f - s_.albedo_table->Albedo(wi.z, s_.roughness));
    return f;
  }

  // Samples wi; returns false if the sample is below the surface. *f and *pdf as Eval.
  bool Sample(float u1, float u2, float u_lobe, Vec3f* wi, Vec3f* f, float* pdf) const {
    if (!valid_) return false;
    if (u_lobe < p_spec_) {
      const Vec3f h = SampleGgxVisibleNormal(wo_, s_.alpha, u1, u2);
      *wi = h * (2.0f * scenes::Dot(wo_, h)) - wo_;
    } else {
      const float r = std::sqrt(u1);
      float sin_phi, cos_phi;
      SinCos2Pi(u2, &sin_phi, &cos_phi);
      *wi = {r * cos_phi, r * sin_phi, std::sqrt(MaxF(1.0f - u1, 0.0f))};
    }
    if (wi->z <= 0.0f) return false;
    *f = Eval(*wi, pdf);
    return *pdf > 0.0f;
  }

 private:
  static float Pow5(float x) {
    const float x2 = x * x;
    return x2 * x2 * x;
  }

  // ms_ = F_ms (1 - E(mu_o)) / (pi (1 - E_avg)), the factor of f_ms that depends on wo alone.
  void SetUpCompensation() {
    const float e_avg = s_.albedo_table->AverageAlbedo(s_.roughness);
    if (!(1.0f - e_avg > 1e-4f)) return;  // Smooth: nothing is lost to multiple scattering.
    const Vec3f f_avg = f0_ + (Vec3f{1, 1, 1} - f0_) * (1.0f / 21.0f);
    const float e_o = s_.albedo_table->Albedo(wo_.z, s_.roughness);
    for (int c = 0; c < 3; ++c) {
      const float fa = f_avg[c];
      const float f_ms = fa * fa * e_avg / (1.0f - fa * (1.0f - e_avg));
      ms_[c] = f_ms * (1.0f - e_o) / (kPi * (1.0f - e_avg));
    }
    compensate_ = true;
  }

  SurfacePoint s_;
  Vec3f wo_;
  bool valid_;
  float p_spec_, a2_, lambda_o_;
  Vec3f f0_, diffuse_;
  bool compensate_ = false;
  Vec3f ms_;
};

}  // namespace codedvo::renderer
