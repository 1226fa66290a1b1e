// GGX directional albedo table; see ggx_albedo.h.
#include "renderer/ggx_albedo.h"

#include <algorithm>
#include <cmath>

#include "renderer/bsdf.h"

namespace codedvo::renderer {
namespace {

constexpr int kStrata = 24;  // kStrata^2 visible-normal samples per table entry.

// Table coordinate of value in [0, 1] on kSize nodes: index and weight of the next node.
void Locate(float value, int* index, float* weight) {
  const float t = std::clamp(value, 0.0f, 1.0f) * (GgxAlbedoTable::kSize - 1);
  *index = std::min(static_cast<int>(t), GgxAlbedoTable::kSize - 2);
  *weight = t - *index;
}

// E(cos_o, alpha) by stratified visible-normal sampling: per sample the weight is G1(wi).
float IntegrateAlbedo(float cos_o, float alpha) {
  const float sin_o = std::sqrt(std::max(0.0f, 1.0f - cos_o * cos_o));
  const Vec3f wo = {sin_o, 0.0f, cos_o};
  const float a2 = alpha * alpha;
  double sum = 0.0;
  for (int i = 0; i < kStrata; ++i)
    for (int j = 0; j < kStrata; ++j) {
      const float u1 = (i + 0.5f) / kStrata, u2 = (j + 0.5f) / kStrata;
      const Vec3f h = SampleGgxVisibleNormal(wo, alpha, u1, u2);
      const Vec3f wi = h * (2.0f * scenes::Dot(wo, h)) - wo;
      if (wi.z <= 0.0f) continue;
      sum += SmithG1OverCos(wi.z, a2) * wi.z;
    }
  return static_cast<float>(sum / (kStrata * kStrata));
}

}  // namespace

GgxAlbedoTable::GgxAlbedoTable() : albedo_(kSize * kSize), average_(kSize) {
  for (int r = 0; r < kSize; ++r) {
    const float roughness = std::max(static_cast<float>(r) / (kSize - 1), 0.03f);
    const float alpha = roughness * roughness;
    double average = 0.0;
    for (int c = 0; c < kSize; ++c) {
      // Cosine 0 is approached but not used (the view would lie in the surface).
      const float cos_o = std::max(static_cast<float>(c) / (kSize - 1), 1e-3f);
      albedo_[r * kSize + c] = IntegrateAlbedo(cos_o, alpha);
    }
    // E_avg = 2 int E(mu) mu dmu, by the trapezoidal rule on the table's nodes.
    for (int c = 0; c + 1 < kSize; ++c) {
      const float mu0 = static_cast<float>(c) / (kSize - 1), mu1 = (c + 1.0f) / (kSize - 1);
      average += (albedo_[r * kSize + c] * mu0 + albedo_[r * kSize + c + 1] * mu1) * (mu1 - mu0);
    }
    average_[r] = static_cast<float>(average);
  }
}

float GgxAlbedoTable::Albedo(float cos_o, float roughness) const {
  int r, c;
  float wr, wc;
  Locate(roughness, &r, &wr);
  Locate(cos_o, &c, &wc);
  const float* row0 = &albedo_[r * kSize];
  const float* row1 = &albedo_[(r + 1) * kSize];
  const float e0 = row0[c] + (row0[c + 1] - row0[c]) * wc;
  const float e1 = row1[c] + (row1[c + 1] - row1[c]) * wc;
  return e0 + (e1 - e0) * wr;
}

float GgxAlbedoTable::AverageAlbedo(float roughness) const {
  int r;
  float wr;
  Locate(roughness, &r, &wr);
  return average_[r] + (average_[r + 1] - average_[r]) * wr;
}

}  // namespace codedvo::renderer
