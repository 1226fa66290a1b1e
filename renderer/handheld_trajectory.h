// Smooth handheld-like camera paths inside a scene's free space: a centripetal Catmull-Rom
// spline (Yuksel et al., CAD 2011) through random collision-free waypoints, walked at constant
// speed and sampled at a fixed frame rate, looking roughly along the path with a slowly
// wandering gaze and a small smooth rotation jitter (sums of sinusoids with random phases).
// Every sampled position keeps a clearance from all geometry, checked with rays. Deterministic
// from the seed.
#pragma once

#include <cstdint>

#include "core/trajectory.h"
#include "renderer/ray_caster.h"
#include "scenes/scene.h"

namespace codedvo::renderer {

struct HandheldOptions {
  int frames = 300;           // Poses to generate.
  double fps = 30.0;          // Frame rate; pose i has timestamp start_s + i / fps.
  double start_s = 0.0;       // Timestamp of the first pose, seconds.
  uint64_t seed = 1;          // Seeds waypoints, gaze and jitter.
  double speed_mps = 0.4;     // Walking speed along the spline.
  double clearance_m = 0.3;   // Minimum distance from any surface.
  double height_min_m = 1.1;  // Camera height above the floor below it, lower bound.
  double height_max_m = 1.6;  // Upper bound.
  double gaze_deg = 20.0;     // Amplitude of the slow left-right gaze wander.
  double jitter_deg = 0.6;    // Amplitude of the rotation jitter (roll, pitch, yaw).
  int attempts = 50;          // Whole-path retries before giving up.

  // Throws codedvo::Error naming the first field out of range.
  void Check() const;
};

// Generates a trajectory (world_from_cam, camera x right / y down / z forward, upright: camera
// y is close to world -Y). Throws codedvo::Error if no collision-free path is found.
Trajectory MakeHandheldTrajectory(const scenes::Scene& scene, const RayCaster& caster,
                                  const HandheldOptions& options);

}  // namespace codedvo::renderer
