// Ray queries against a scene's triangles through Embree 3 (Wald et al., "Embree: A Kernel
// Framework for Efficient CPU Ray Tracing", SIGGRAPH 2014). Embree headers stay in the .cc; the
// device and scene handles are owned here and released in the destructor.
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

class RayCaster {
 public:
  // Builds the BVH over scene's triangles. Throws codedvo::Error if Embree fails.
  explicit RayCaster(const scenes::Scene& scene);
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  // Closest hit along origin + t dir, t in (t_min, t_max). dir must be unit length.
  RayHit Intersect(scenes::Vec3f origin, scenes::Vec3f dir, float t_min, float t_max) const;
  // Closest hits of n rays from one origin (a pixel's camera rays), hits[i] for dirs[i], t in
  // (0, inf). Embree traces them as coherent packets, which is faster than n Intersect calls
  // when the directions are close.
  void IntersectCoherent(scenes::Vec3f origin, const scenes::Vec3f* dirs, int n,
                         RayHit* hits) const;
  // True if any triangle lies along origin + t dir, t in (t_min, t_max).
  bool Occluded(scenes::Vec3f origin, scenes::Vec3f dir, float t_min, float t_max) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace codedvo::renderer
