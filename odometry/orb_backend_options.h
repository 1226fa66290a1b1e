// Options of the ORB backend (odometry/orb_tracker.h); kept apart so that odometry.h does not
// pull in the tracker's internals.
#pragma once

#include "core/option_table.h"
#include "odometry/orb_features.h"

namespace codedvo::odometry {

struct OrbBackendOptions {
  OrbOptions features;              // Extraction (ORB-SLAM2: 1000, 8 levels, 1.2, 20/7).
  double th_depth_m = 3.0;          // Close/far split of keypoints (ORB-SLAM2's ThDepth).
  double virtual_baseline_m = 0.2;  // bf / fx of the depth residual u_R = u - bf / z. ORB-SLAM2
                                    // uses the Kinect's 0.08 m: its depth is a disparity match.
                                    // Rendered or predicted depth is better than 1/8 px of such
                                    // disparity, and 0.08 m lets bundle adjustment slide points
                                    // along their rays (0.2 m: 4.4 mm ATE on the builtin
                                    // diningroom against 7.1 mm).
  double motion_window_px = 15.0;   // Search radius from the motion model, level 0.
  double local_window_px = 3.0;     // Search radius factor for local-map points.
  int min_motion_matches = 20;      // Fewer motion-model matches: try the keyframe.
  int min_local_map_inliers = 30;   // Fewer after the local map: tracking is lost.
  int max_frames_between_keyframes = 30;  // After this gap a weak frame becomes a keyframe
                                          // (ORB-SLAM2: fps).
  int min_frames_between_keyframes = 0;   // Before this gap only a very weak one does.
  int max_local_keyframes = 20;           // Free keyframes in local bundle adjustment.
  bool local_bundle_adjustment = true;    // Refine keyframes and points at each keyframe.
  bool cull_keyframes = true;             // Cull keyframes whose close points others see.

  // Throws naming the field for a bad value.
  void Check() const;
  static OptionTable<OrbBackendOptions> Table();
};

}  // namespace codedvo::odometry
