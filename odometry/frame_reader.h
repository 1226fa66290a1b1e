// Reading one odometry frame: the colour and depth files, checked against each other and the
// intrinsics, the depth's outliers replaced (depth_filter.h), the colour unsharp-masked
// (unsharp_mask.h) and reduced to 8-bit grey (Rec. 601 luma of the sRGB codes, as cv::cvtColor
// and ORB-SLAM2's tracker). Internal to the odometry backends.
#pragma once

#include "core/image.h"
#include "odometry/odometry.h"
#include "odometry/orb_features.h"

namespace codedvo::odometry {

struct TrackingInput {
  GreyImage grey;  // Sharpened luma, 8 bits.
  Image depth_m;   // 1 channel, metres; 0 where invalid (no return, +inf or rejected).
};

// Throws codedvo::Error naming the file for a missing or unreadable file, a size that differs
// from the intrinsics or between colour and depth, NaN or negative depth, or no valid depth.
// repair_depth: replace the depth outliers of the whole map (the dense backend; the orb backend
// repairs only the pixels it samples).
TrackingInput ReadTrackingInput(const FrameFiles& files, const Intrinsics& intrinsics,
                                const OdometryOptions& options, bool repair_depth);

}  // namespace codedvo::odometry
