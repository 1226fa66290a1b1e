// A built-in synthetic RGB-D frame for demos, tests and benchmarks: textured fronto-parallel
// planes at known metric depths (a far wall, a middle board and a near card), optionally over a
// floor that slants through every depth in between. Deterministic from a seed.
#pragma once

#include <cstdint>

#include "core/image.h"

namespace codedvo {

struct SyntheticRgbdOptions {
  int width = 640;             // Image width in pixels.
  int height = 480;            // Image height in pixels.
  uint64_t seed = 1;           // Seeds the texture noise.
  double far_depth_m = 4.5;    // Depth of the back wall.
  double mid_depth_m = 1.6;    // Depth of the middle board.
  double near_depth_m = 0.7;   // Depth of the near card.
  bool slanted_floor = false;  // Add a floor ramp from near_depth_m to beyond far_depth_m.

  // Throws codedvo::Error naming the field that is out of range.
  void Check() const;
};

struct RgbdFrame {
  Image rgb_linear;  // Linear RGB in [0, 1], 3 channels.
  Image depth_m;     // Planar z-depth in metres, 1 channel, every pixel valid (> 0).
};

// Renders the frame: rich multi-scale texture (checkers, stripes, value noise) on every plane so
// that the coded blur and ORB features have structure at every depth.
RgbdFrame MakeSyntheticRgbd(const SyntheticRgbdOptions& options);

}  // namespace codedvo
