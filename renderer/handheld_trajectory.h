// Smooth handheld-like camera paths that look into a scene's content.
// - Position: a centripetal Catmull-Rom spline (Yuksel et al., CAD 2011) through random
//   collision-free waypoints, walked at constant speed and sampled at a fixed frame rate. Every
//   sampled position keeps a clearance from all geometry, checked with rays.
// - Gaze: a sequence of look-at targets, visible surface points at least target_min_m away,
//   each the best of 48 random candidates (directions with pitch in the limits, their first
//   hit) by the score of the views it gives: from each position it will be looked at from
//   (every 0.5 s of the turn toward it and of its hold), a coarse 12 x 9 ray grid over
//   view_fov_deg gives planar depths and
//     view = min(p90 - p10, 2.5 m) / 2.5 m + min((1 / p10 - 1 / p90) / 0.6 m^-1, 1)
//            + min(S / 0.2, 1) - 2 max(0, 1.4 m - median) / m - 0.5 max(0, median - 3.5 m) / m
//            - 4 (fraction of rays that miss),
//   S the fraction of grid points where the inverse depth bends (second difference along a
//   row or column above 0.03 / m: zero on planes, high at furniture edges); the spread in
//   inverse depth (defocus is linear in it) rewards near content. A candidate scores the
//   average of the mean and the worst view, plus 0.3 min(turn / 50 deg, 1) (somewhere new) plus
//   0.15 u (u uniform in [0, 1), variety). So views hold furniture in front of walls and the
//   room's depth instead of one wall. A target is held for a random time in
//   [hold_min_s, hold_max_s], then the camera turns to the next one, yaw and pitch blended by a
//   smoothstep over (turn angle) / turn_rate_dps (at least 0.8 s). Pitch stays within the
//   limits, roll is a slow small wander (the camera stays upright), and a slow gaze wander and a
//   small rotation jitter (sums of sinusoids with random phases) are added on top.
// Deterministic from the seed.
#pragma once

#include <cstdint>

#include "core/option_table.h"
#include "core/trajectory.h"
#include "renderer/ray_caster.h"
#include "scenes/scene.h"

namespace codedvo::renderer {

struct HandheldOptions {
  int frames = 300;              // Poses to generate.
  double fps = 30.0;             // Frame rate; pose i has timestamp start_s + i / fps.
  double start_s = 0.0;          // Timestamp of the first pose, seconds.
  uint64_t seed = 1;             // Seeds waypoints, look-at targets, wander and jitter.
  double speed_mps = 0.4;        // Walking speed along the spline.
  double clearance_m = 0.3;      // Minimum distance from any surface.
  double height_min_m = 1.1;     // Camera height above the floor below it, lower bound.
  double height_max_m = 1.6;     // Upper bound.
  double target_min_m = 1.5;     // Look-at targets lie at least this far from the camera.
  double hold_min_s = 2.0;       // A target is looked at for a random time in [hold_min_s,
  double hold_max_s = 4.5;       //   hold_max_s] after the turn toward it.
  double turn_rate_dps = 35.0;   // Mean angular speed of a turn to the next target, deg/s.
  double pitch_min_deg = -22.0;  // Camera pitch limits, degrees (negative looks down).
  double pitch_max_deg = 0.0;    // Upper limit.
  double view_fov_deg = 67.2;    // Horizontal field of view the views are scored with (4:3).
  double gaze_deg = 4.0;         // Amplitude of the slow gaze wander around the target (yaw).
  double roll_deg = 1.5;         // Amplitude of the slow roll wander.
  double jitter_deg = 0.6;       // Amplitude of the rotation jitter (roll, pitch, yaw).
  int attempts = 50;             // Whole-path retries before giving up.

  // Throws codedvo::Error naming the first field out of range.
  void Check() const;
  // Every field, one line each: JSON keys (the field names), help and flags
  // (core/option_table.h).
  static OptionTable<HandheldOptions> Table();
};

// Generates a trajectory (world_from_cam, camera x right / y down / z forward, upright: camera
// y is close to world -Y). Throws codedvo::Error if no collision-free path is found.
Trajectory MakeHandheldTrajectory(const scenes::Scene& scene, const RayCaster& caster,
                                  const HandheldOptions& options);

}  // namespace codedvo::renderer
