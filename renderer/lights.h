// The light table of a scene, built once per tracer: emissive triangles chosen by power
// (area x mean emission) against punctual lights, plus per-triangle geometry that every hit needs.
// Next-event estimation (renderer/integrator.cc) samples it; its pmf gives the light pdf of
// BSDF-sampled hits for multiple importance sampling (Veach thesis 1997, eq. 9.13).
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/compact_texture.h"
#include "scenes/scene.h"

namespace codedvo::renderer {

struct LightTable {
  std::vector<uint32_t> triangles;    // Emissive triangles.
  std::vector<float> cdf;             // Over triangles, by area x mean emission.
  std::vector<float> pmf;             // Per scene triangle: selection probability (0 if none).
  std::vector<float> area;            // Per emissive triangle.
  float punctual_probability = 0.0f;  // Probability of choosing a punctual light.
  bool any = false;                   // Any punctual light or emissive triangle.
  // Per scene triangle (not only emitters), precomputed once so that a hit costs no cross
  // product, square root and division: unit front normal (v1 - v0) x (v2 - v0) / |.| and
  // |(v1 - v0) x (v2 - v0)| (twice the area).
  std::vector<scenes::Vec3f> front_normal;
  std::vector<float> area2;
  std::vector<CompactTexture> textures;  // Per scene texture.
};

// The light table of scene (which must pass Scene::Check). Punctual lights get probability 1/2
// when the scene also has emitters, 1 when it has none.
LightTable BuildLightTable(const scenes::Scene& scene);

}  // namespace codedvo::renderer
