// Light table construction; see lights.h.
#include "renderer/lights.h"

namespace codedvo::renderer {

using scenes::Cross;
using scenes::Length;
using scenes::Vec3f;

LightTable BuildLightTable(const scenes::Scene& scene) {
  LightTable l;
  l.pmf.assign(scene.triangles.size(), 0.0f);
  for (const scenes::Texture& t : scene.textures)
    l.textures.emplace_back(t);
  l.front_normal.resize(scene.triangles.size());
  l.area2.resize(scene.triangles.size());
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const auto& v = scene.triangles[i].v;
    const Vec3f p0 = scene.positions[v[0]];
    const Vec3f cross = Cross(scene.positions[v[1]] - p0, scene.positions[v[2]] - p0);
    l.area2[i] = Length(cross);
    l.front_normal[i] = cross / std::fmax(l.area2[i], 1e-30f);
  }
  double total = 0.0;
  std::vector<double> weights;
  for (size_t i = 0; i < scene.triangles.size(); ++i) {
    const scenes::Material& m = scene.materials[scene.triangles[i].material];
    const float e = scenes::Average(m.emission);
    if (e <= 0.0f) continue;
    const auto& v = scene.triangles[i].v;
    const float a = 0.5f * Length(Cross(scene.positions[v[1]] - scene.positions[v[0]],
                                        scene.positions[v[2]] - scene.positions[v[0]]));
    if (a <= 0.0f) continue;
    l.triangles.push_back(static_cast<uint32_t>(i));
    l.area.push_back(a);
    weights.push_back(static_cast<double>(a) * e);
    total += weights.back();
  }
  const bool has_area = total > 0.0;
  const bool has_punctual = !scene.lights.empty();
  l.punctual_probability = has_punctual ? (has_area ? 0.5f : 1.0f) : 0.0f;
  double running = 0.0;
  for (size_t j = 0; j < l.triangles.size(); ++j) {
    running += weights[j];
    l.cdf.push_back(static_cast<float>(running / total));
    l.pmf[l.triangles[j]] =
        static_cast<float>(weights[j] / total) * (1.0f - l.punctual_probability);
  }
  if (!l.cdf.empty()) l.cdf.back() = 1.0f;
  l.any = has_area || has_punctual;
  return l;
}

}  // namespace codedvo::renderer
