// ORB features spread over the image as in ORB-SLAM2's extractor (Mur-Artal and Tardos,
// "ORB-SLAM2", IEEE T-RO 2017, and ORB-SLAM, T-RO 2015, section III-A):
// - a pyramid of `levels` images, level l scaled by 1 / s^l (s = scale_factor, 1.2);
// - a share of the features per level in geometric progression, n_l = N (1 - 1/s) / (1 - 1/s^L)
//   s^-l (the last level takes the rest);
// - FAST-9 (Rosten and Drummond 2006) on a grid of ~30 px cells, threshold `fast_threshold`, and
//   again at `min_fast_threshold` in cells where that finds nothing, so low-texture regions still
//   get features, and (our addition) at `lowest_fast_threshold` in cells still empty while the
//   level has fewer corners than its share: the coded images' PSFs (5-8 px RMS radius) leave
//   almost no corner at 20 and few at 7;
// - the corners of each level spread over the image by a quadtree that keeps the strongest
//   response per node until there are n_l nodes;
// - orientation by the intensity centroid of a radius-15 disc (Rublee et al., "ORB", ICCV 2011),
//   and the 256-bit rBRIEF descriptor on the level image after a 7x7, sigma 2 Gaussian (OpenCV's
//   ORB, called on each level with the keypoints given).
// OpenCV stays inside orb_features.cc.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/option_table.h"

namespace codedvo::odometry {

// An 8-bit grey image, row-major, width * height bytes.
struct GreyImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;
  uint8_t At(int x, int y) const { return pixels[static_cast<size_t>(y) * width + x]; }
};

struct OrbOptions {
  int features = 1000;            // Keypoints per frame, over all levels (about: cells may lack).
  int levels = 8;                 // Pyramid levels.
  double scale_factor = 1.2;      // Scale between consecutive levels.
  int fast_threshold = 20;        // FAST threshold, grey levels.
  int min_fast_threshold = 7;     // FAST threshold in cells where fast_threshold finds nothing.
  int lowest_fast_threshold = 3;  // Then in cells still empty while a level has fewer corners
                                  // than its share (blurred images: coded frames); not below
                                  // min_fast_threshold: no third pass.

  // Throws naming the field for a bad value.
  void Check() const;
  static OptionTable<OrbOptions> Table();
};

using OrbDescriptor = std::array<uint64_t, 4>;  // 256 bits.

struct OrbKeypoint {
  float x = 0, y = 0;   // Position in level-0 pixels ((0, 0): centre of the top-left pixel).
  int level = 0;        // Pyramid level it was detected in.
  float angle_deg = 0;  // Orientation, degrees in [0, 360).
  float response = 0;   // FAST score.
};

struct OrbFeatures {
  std::vector<OrbKeypoint> keypoints;
  std::vector<OrbDescriptor> descriptors;  // descriptors[i] belongs to keypoints[i].
  std::vector<double> level_scales;        // s^l for each level.
};

// Features of one image. The result depends only on the image and the options, not on the
// number of threads (levels may run in parallel through OpenCV's pool). Throws codedvo::Error
// if the image is smaller than 2 x 19 + 1 pixels in either direction.
OrbFeatures ExtractOrb(const GreyImage& image, const OrbOptions& options);

// Number of differing bits, 0..256.
int HammingDistance(const OrbDescriptor& a, const OrbDescriptor& b);

}  // namespace codedvo::odometry
