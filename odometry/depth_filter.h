// Depth outlier repair before tracking: a depth pixel is replaced by the median of the valid
// depths in its (2 r + 1)^2 window where it differs from that median by more than
// max_relative_deviation times the median, unless at least 4 of its neighbours agree with it
// within that tolerance (so a pixel at a depth edge, whose window median may be the other side's,
// keeps its value). The median of a window tolerates any share of
// outliers below one half, so isolated wrong depths (sensor speckle, a depth network's stray
// predictions) go while planes, slopes and depth edges stay: at an edge the window's median is
// one side's depth, and the support rule keeps each pixel on its own side. Replacing rather than
// invalidating matters: with 20 % of the pixels invalid nearly every 3 x 3 neighbourhood has a
// hole, OpenCV's normals fail there, and point-to-plane ICP drifts by decimetres (0.45 m over 20
// frames of the odometry test; 0.49 m unfiltered). Invalid pixels (0) stay invalid.
#pragma once

#include "core/image.h"

namespace codedvo::odometry {

// depth_m (1 channel, metres, 0 invalid) with its outliers replaced by their window's median.
// radius >= 1; max_relative_deviation > 0. Throws codedvo::Error for a bad argument.
Image RejectDepthOutliers(const Image& depth_m, double max_relative_deviation, int radius = 2);

// RejectDepthOutliers(depth_m, ...).At(x, y) without filtering the rest of the map (the orb
// backend needs the depth at its keypoints only). Throws as it, or for a pixel outside the map.
float RepairedDepthAt(const Image& depth_m, int x, int y, double max_relative_deviation,
                      int radius = 2);

}  // namespace codedvo::odometry
