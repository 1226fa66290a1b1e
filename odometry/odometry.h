// RGB-D visual odometry over a list of frames (colour + metric depth), camera-to-world poses out.
//
// Backend "orb" (the default): feature-based tracking and local mapping in the manner of
// ORB-SLAM2's RGB-D mode without loop closing (odometry/orb_tracker.h).
//
// Backend "dense": frame-to-frame direct RGB-D alignment with OpenCV contrib's rgbd module
// (cv::rgbd::RgbdOdometry: Steinbruecker, Sturm, Cremers, "Real-Time Visual Odometry from Dense
// RGB-D Images", ICCV workshops 2011; ICPOdometry: point-to-plane ICP as in KinectFusion,
// Newcombe et al. 2011; RgbdICPOdometry: both terms). Frame k's pose is
//   world_from_cam_k = world_from_cam_{k-1} (cam_k_from_cam_{k-1})^-1,
// starting from the identity (or the first ground-truth pose, if given). Where alignment fails
// the tracker counts a loss and keeps the constant-velocity prediction, so the trajectory has one
// pose per frame. OpenCV stays inside the .cc files.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/enum_names.h"
#include "core/image.h"
#include "core/option_table.h"
#include "core/trajectory.h"
#include "odometry/intrinsics.h"
#include "odometry/orb_backend_options.h"
#include "odometry/unsharp_mask.h"

namespace codedvo::odometry {

enum class DenseMethod { kRgbd, kIcp, kRgbdIcp };
inline constexpr EnumEntry<DenseMethod> kDenseMethodNames[] = {
    {DenseMethod::kRgbd, "rgbd"}, {DenseMethod::kIcp, "icp"}, {DenseMethod::kRgbdIcp, "rgbd_icp"}};

struct DenseOptions {
  DenseMethod method = DenseMethod::kRgbdIcp;  // Photometric, geometric (ICP) or both.
  double min_depth_m = 0.1;                    // Depth below this is not used, metres.
  double max_depth_m = 10.0;                   // Depth above this is not used, metres.
  double max_depth_diff_m = 0.07;  // Correspondences further apart in depth are dropped.
  double max_points_part = 0.07;   // Share of the pixels used per pyramid level.
  double max_translation_m = 0.3;  // A frame-to-frame motion above this is a loss.
  double max_rotation_deg = 20.0;  // A frame-to-frame rotation above this is a loss.

  // Throws naming the field for a bad value.
  void Check() const;
  static OptionTable<DenseOptions> Table();
};

enum class Backend { kOrb, kDense };
inline constexpr EnumEntry<Backend> kBackendNames[] = {{Backend::kOrb, "orb"},
                                                       {Backend::kDense, "dense"}};

struct OdometryOptions {
  Backend backend = Backend::kOrb;        // Tracking method.
  UnsharpOptions unsharp;                 // Applied to the colour before tracking.
  double depth_outlier_deviation = 0.05;  // Depth this far (relative) from its 5x5 median is
                                          // replaced by it (odometry/depth_filter.h); 0: off.
  OrbBackendOptions orb;                  // The orb backend's parameters.
  DenseOptions dense;                     // The dense backend's parameters.
  int threads = 0;  // Worker threads; 0: all cores. orb: with 2 or more, the next frame is read
                    // and its features extracted while this one is tracked.

  void Check() const;
  static OptionTable<OdometryOptions> Table();
};

// One input frame: files and timestamp.
struct FrameFiles {
  double timestamp_s = 0.0;
  std::filesystem::path rgb;    // 8/16-bit sRGB colour (or grey) image.
  std::filesystem::path depth;  // Metric depth (core/depth_io.h formats); 0 = invalid.
  double depth_scale = 5000.0;  // Integer PNG depth codes per metre.
};

struct OdometryResult {
  Trajectory trajectory;  // One camera-to-world pose per frame, in input order.
  int frames = 0;
  int tracked = 0;    // Frames tracked (the first counts).
  int losses = 0;     // Frames where tracking failed (prediction kept; orb: the map restarts).
  int keyframes = 0;  // orb: keyframes made (0 for dense).
  int culled_keyframes = 0;       // orb: of those, culled as redundant.
  int triangulated_points = 0;    // orb: map points made from matches between keyframes.
  double tracking_seconds = 0.0;  // orb: feature extraction and tracking (keyframe insertion
                                  // included) summed over the frames, without reading,
                                  // preprocessing and local mapping: what ORB-SLAM2 times as
                                  // TrackRGBD, its local mapping running on another thread.
  double mapping_seconds = 0.0;   // orb: local mapping, run inline after each keyframe.
  double seconds = 0.0;           // Wall time, reading and preprocessing included.
};

// Tracks frames in order (each depth map filtered by RejectDepthOutliers first). world_from_first
// is the first frame's pose. progress(done, tracked) is called after each frame (may be empty).
// Throws codedvo::Error naming the file for a missing or unreadable frame, a depth map whose size
// differs from its colour image or from the intrinsics, a depth map with no valid pixel, NaN or
// negative depth.
OdometryResult RunOdometry(
    const std::vector<FrameFiles>& frames, const Intrinsics& intrinsics,
    const OdometryOptions& options,
    const Eigen::Isometry3d& world_from_first = Eigen::Isometry3d::Identity(),
    const std::function<void(int, int)>& progress = {});

}  // namespace codedvo::odometry
