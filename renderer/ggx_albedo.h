// Directional albedo of the single-scattering GGX lobe with Fresnel 1, for Kulla-Conty energy
// compensation (Kulla & Conty, "Revisiting Physically Based Shading at Imageworks", SIGGRAPH 2017
// course; Turquin, "Practical multiple scattering compensation for microfacet models", 2019):
//   E(mu_o, alpha) = int_H D G / (4 mu_o mu_i) mu_i dw_i,   E_avg(alpha) = 2 int_0^1 E(mu) mu dmu,
// tabulated once per tracer by a fixed stratified quadrature (so the table, and every image, is
// the same on every run): visible-normal samples (Heitz 2018) give the weight G1(w_i) per sample.
// The missing energy 1 - E is put back by the lobe
//   f_ms = F_ms (1 - E(mu_o)) (1 - E(mu_i)) / (pi (1 - E_avg)),
//   F_ms = F_avg^2 E_avg / (1 - F_avg (1 - E_avg)),  F_avg = f0 + (1 - f0) / 21 (Schlick),
// so that a white furnace with a rough white metal (F = 1) reflects exactly 1.
#pragma once

#include <vector>

namespace codedvo::renderer {

class GgxAlbedoTable {
 public:
  // Tabulates E over kSize x kSize cosines and roughnesses (about 30 ms; built only for the gltf
  // model).
  GgxAlbedoTable();

  // E(mu_o, alpha) for cos_o in [0, 1] and roughness in [0, 1] (alpha = roughness^2),
  // bilinear in the table.
  float Albedo(float cos_o, float roughness) const;
  // E_avg(alpha) for roughness in [0, 1].
  float AverageAlbedo(float roughness) const;

  static constexpr int kSize = 32;

 private:
  std::vector<float> albedo_;   // [roughness][cos], kSize x kSize.
  std::vector<float> average_;  // [roughness].
};

}  // namespace codedvo::renderer
