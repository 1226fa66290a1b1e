// Ray queries against a scene's triangles through Embree 3 (Wald et al., "Embree: A Kernel
// Framework for Efficient CPU Ray Tracing", SIGGRAPH 2014). Embree headers stay in the .cc; the
// device and scene handles are owned here and released in the destructor. Triangles of alpha
// mask and blend materials (scenes::AlphaMode) and of transmissive ones go into a second Embree
// geometry whose filter
// function rejects hits where the surface is absent, so every query (closest hit, shadow ray,
// camera packet) sees through the holes while opaque triangles pay nothing for it.
#pragma once

#include <cstdint>
#include <memory>

#include "scenes/scene.h"

namespace codedvo::renderer {

struct RayHit {
  bool hit = false;
  float t = 0.0f;         // Distance along the (unit) direction.
  uint32_t triangle = 0;  // Index into Scene::triangles.
  float b1 = 0.0f;        // Barycentric weight of vertex 1.
  float b2 = 0.0f;        // Barycentric weight of vertex 2.
};

// The expected coverage of material m at texture coordinate uv: 1 for opaque materials, 0 or 1
// for alpha masks (alpha >= cutoff), alpha for blend (factor x base colour texture alpha), times
// 1 - transmission (factor x texture R) for KHR_materials_transmission.
float Coverage(const scenes::Scene& scene, const scenes::Material& m, scenes::Vec2f uv);

// Whether a ray finds the surface of m at uv; u_blend in [0, 1) is the ray's random number for
// kBlend, which is present with probability Coverage.
bool SurfacePresent(const scenes::Scene& scene, const scenes::Material& m, scenes::Vec2f uv,
                    float u_blend);

class RayCaster {
 public:
  // Builds the BVH over scene's triangles. scene must outlive the caster (alpha tests read its
  // materials and textures). Throws codedvo::Error if Embree fails.
  explicit RayCaster(const scenes::Scene& scene);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Closest hit along origin + t dir, t in (t_min, t_max). dir must be unit length. With
  // solid_cutouts, alpha-masked, blended and transmissive surfaces count as solid everywhere
  // (collision queries: a camera path must not pass through a fence or a window pane).
  RayHit Intersect(scenes::Vec3f origin, scenes::Vec3f dir, float t_min, float t_max,
                   bool solid_cutouts = false) const;
  // Closest hits of n rays from one origin (a pixel's camera rays), hits[i] for dirs[i], t in
  // (0, inf). Embree traces them as coherent packets, which is faster than n Intersect calls
  // when the directions are close.
  void IntersectCoherent(scenes::Vec3f origin, const scenes::Vec3f* dirs, int n,
                         RayHit* hits) const;
  // True if any triangle lies along origin + t dir, t in (t_min, t_max).
  bool Occluded(scenes::Vec3f origin, scenes::Vec3f dir, float t_min, float t_max) const;

  // The Embree state, defined in the .cc (named here for its Embree callbacks).
  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace codedvo::renderer
