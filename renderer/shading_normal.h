// Bending of invalid shading normals as Blender Cycles does (its ensure_valid_reflection, in
// kernel/closure/bsdf_util.h): an interpolated or normal-mapped normal N can tilt so far from
// the geometric normal Ng that the mirror reflection of the view direction about N points below
// the surface. Falling back to Ng then darkens smoothed geometry (the shared Cornell box's ceiling
// by 20-27 %); instead N is rotated toward Ng, in the plane of N and Ng, just far enough that the
// reflection R' = 2 (N'.I) N' - I leaves the surface at the threshold t = min(0.9 (Ng.I), 0.01):
//
//   N' = cos(theta) Ng + sin(theta) X,  X = normalize(N - (N.Ng) Ng),
//   R'.Ng = t  <=>  I_z cos(2 theta) + I_x sin(2 theta) = t        (I_z = I.Ng, I_x = I.X),
//   theta = (alpha + beta) / 2,  alpha = atan2(I_x, I_z),  beta = acos(t / sqrt(I_x^2 + I_z^2)),
//
// the root nearest N (theta = 0, N' = Ng, is always valid since R.Ng = I_z >= t there).
#pragma once

#include <cmath>

#include "scenes/vec.h"

namespace codedvo::renderer {

// N, or N bent toward ng so that the reflection of i about it lies at least
// min(0.9 (ng.i), 0.01) above the surface (see above). ng, i and n are unit vectors with
// ng.i > 0 (i points away from the surface, toward the viewer, on ng's side).
inline scenes::Vec3f EnsureValidReflection(scenes::Vec3f ng, scenes::Vec3f i, scenes::Vec3f n) {
  using scenes::Dot;
  const float i_z = Dot(ng, i);
  const float threshold = std::fmin(0.9f * i_z, 0.01f);
  const scenes::Vec3f r = n * (2.0f * Dot(n, i)) - i;
  if (Dot(ng, r) >= threshold) return n;
  const scenes::Vec3f tangent = n - ng * Dot(n, ng);
  const float length = std::sqrt(Dot(tangent, tangent));
  if (!(length > 1e-6f)) return ng;  // n is (anti)parallel to ng: nothing to bend in.
  const scenes::Vec3f x = tangent / length;
  const float i_x = Dot(i, x);
  const float rho = std::sqrt(i_x * i_x + i_z * i_z);
  const float beta = std::acos(std::fmin(threshold / rho, 1.0f));
  const float theta = std::fmax(0.5f * (std::atan2(i_x, i_z) + beta), 0.0f);
  return scenes::Normalize(ng * std::cos(theta) + x * std::sin(theta));
}

}  // namespace codedvo::renderer
