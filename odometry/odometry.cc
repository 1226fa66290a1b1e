// RGB-D odometry over frame files; see odometry.h.
#include "odometry/odometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>

#include "core/error.h"
#include "core/progress.h"
#include "odometry/frame_reader.h"
#include "odometry/orb_tracker.h"
#include "odometry/prefetch_queue.h"

namespace codedvo::odometry {
namespace {

struct Frame {
  cv::Mat grey;   // CV_8UC1.
  cv::Mat depth;  // CV_32FC1 metres, NaN where invalid (RgbdOdometry's convention).
};

// The 8-bit quantisation of the grey image is what RgbdOdometry expects.
Frame ReadFrame(const FrameFiles& files, const Intrinsics& k, const OdometryOptions& options) {
  TrackingInput input = ReadTrackingInput(files, k, options, true);
  Frame f;
  f.grey = cv::Mat(input.grey.height, input.grey.width, CV_8UC1);
  std::copy(input.grey.pixels.begin(), input.grey.pixels.end(), f.grey.data);
  f.depth = cv::Mat(input.depth_m.height, input.depth_m.width, CV_32FC1);
  float* depth = f.depth.ptr<float>();
  for (size_t p = 0; p < input.depth_m.PixelCount(); ++p) {
    const float z = input.depth_m.pixels[p];
    depth[p] = z > 0.0f ? z : std::numeric_limits<float>::quiet_NaN();
  }
  return f;
}

// The three OpenCV odometries share the motion limits but not a base class that sets them.
template <typename T>
cv::Ptr<cv::rgbd::Odometry> WithMotionLimits(cv::Ptr<T> odometry, const DenseOptions& o) {
  odometry->setMaxTranslation(o.max_translation_m);
  odometry->setMaxRotation(o.max_rotation_deg);
  return odometry;
}

cv::Ptr<cv::rgbd::Odometry> MakeDense(const Intrinsics& k, const DenseOptions& o) {
  const cv::Mat camera = (cv::Mat_<double>(3, 3) << k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  switch (o.method) {
    case DenseMethod::kRgbd:
      return WithMotionLimits(
          cv::rgbd::RgbdOdometry::create(camera, o.min_depth_m, o.max_depth_m, o.max_depth_diff_m,
                                         {}, {}, o.max_points_part),
          o);
    case DenseMethod::kIcp:
      return WithMotionLimits(cv::rgbd::ICPOdometry::create(camera, o.min_depth_m, o.max_depth_m,
                                                            o.max_depth_diff_m, o.max_points_part),
                              o);
    case DenseMethod::kRgbdIcp:
      break;
  }
  return WithMotionLimits(cv::rgbd::RgbdICPOdometry::create(camera, o.min_depth_m, o.max_depth_m,
                                                            o.max_depth_diff_m, o.max_points_part),
                          o);
}

// Sets OpenCV's worker thread count for the guard's lifetime (it is process-wide state).
class CvThreads {
 public:
  explicit CvThreads(int threads) : saved_(cv::getNumThreads()) { cv::setNumThreads(threads); }
  ~CvThreads() { cv::setNumThreads(saved_); }
  CvThreads(const CvThreads&) = delete;
  CvThreads& operator=(const CvThreads&) = delete;

 private:
  int saved_;
};

Eigen::Isometry3d ToIsometry(const cv::Mat& rt) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      m(r, c) = rt.at<double>(r, c);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // Re-orthonormalise: the solver's rotation drifts from SO(3) by rounding.
  t.linear() = Eigen::Quaterniond(m.topLeftCorner<3, 3>()).normalized().toRotationMatrix();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

}  // namespace

void Intrinsics::Check() const {
  Ensure(width > 0 && height > 0, "odometry: intrinsics width and height must be positive");
  Ensure(std::isfinite(fx) && fx > 0 && std::isfinite(fy) && fy > 0,
         "odometry: intrinsics fx and fy must be positive");
  Ensure(std::isfinite(cx) && std::isfinite(cy), "odometry: intrinsics cx and cy must be finite");
}

void DenseOptions::Check() const {
  Ensure(std::isfinite(min_depth_m) && min_depth_m >= 0, "dense: min_depth_m must be >= 0");
  Ensure(std::isfinite(max_depth_m) && max_depth_m > min_depth_m,
         "dense: max_depth_m must exceed min_depth_m");
  Ensure(std::isfinite(max_depth_diff_m) && max_depth_diff_m > 0,
         "dense: max_depth_diff_m must be positive");
  Ensure(std::isfinite(max_points_part) && max_points_part > 0 && max_points_part <= 1,
         "dense: max_points_part must be in (0, 1]");
  Ensure(std::isfinite(max_translation_m) && max_translation_m > 0,
         "dense: max_translation_m must be positive");
  Ensure(std::isfinite(max_rotation_deg) && max_rotation_deg > 0 && max_rotation_deg <= 180,
         "dense: max_rotation_deg must be in (0, 180]");
}

OptionTable<DenseOptions> DenseOptions::Table() {
  using O = DenseOptions;
  OptionTable<O> t;
  t.AddEnum("method", [](O& o) -> DenseMethod& { return o.method; }, kDenseMethodNames,
            "Dense alignment: rgbd (photometric), icp (point-to-plane) or rgbd_icp (both)",
            {"dense-method"});
  t.Add("min_depth_m", &O::min_depth_m, "Nearest depth used, metres", {"min-depth-m"});
  t.Add("max_depth_m", &O::max_depth_m, "Farthest depth used, metres", {"max-depth-m"});
  t.Add("max_depth_diff_m", &O::max_depth_diff_m,
        "Largest depth difference of a correspondence, metres", {"max-depth-diff-m"});
  t.Add("max_points_part", &O::max_points_part, "Share of pixels used per pyramid level",
        {"max-points-part"});
  t.Add("max_translation_m", &O::max_translation_m,
        "Largest frame-to-frame translation before a loss, metres", {"max-translation-m"});
  t.Add("max_rotation_deg", &O::max_rotation_deg,
        "Largest frame-to-frame rotation before a loss, degrees", {"max-rotation-deg"});
  return t;
}

void OrbBackendOptions::Check() const {
  features.Check();
  Ensure(std::isfinite(th_depth_m) && th_depth_m > 0, "orb: th_depth_m must be positive");
  Ensure(std::isfinite(virtual_baseline_m) && virtual_baseline_m > 0,
         "orb: virtual_baseline_m must be positive");
  Ensure(std::isfinite(motion_window_px) && motion_window_px > 0,
         "orb: motion_window_px must be positive");
  Ensure(std::isfinite(local_window_px) && local_window_px > 0,
         "orb: local_window_px must be positive");
  Ensure(min_motion_matches >= 3, "orb: min_motion_matches must be >= 3");
  Ensure(min_local_map_inliers >= 3, "orb: min_local_map_inliers must be >= 3");
  Ensure(max_frames_between_keyframes >= 1, "orb: max_frames_between_keyframes must be >= 1");
  Ensure(min_frames_between_keyframes >= 0 &&
             min_frames_between_keyframes <= max_frames_between_keyframes,
         "orb: min_frames_between_keyframes must be in [0, max_frames_between_keyframes]");
  Ensure(max_local_keyframes >= 1, "orb: max_local_keyframes must be >= 1");
}

OptionTable<OrbBackendOptions> OrbBackendOptions::Table() {
  using O = OrbBackendOptions;
  OptionTable<O> t;
  t.Include(
      OrbOptions::Table(), [](O& o) -> OrbOptions& { return o.features; }, "");
  t.Add("th_depth_m", &O::th_depth_m, "Close/far keypoint depth split (ThDepth), metres",
        {"th-depth-m"});
  t.Add("virtual_baseline_m", &O::virtual_baseline_m,
        "Virtual stereo baseline of the depth residual, metres", {"virtual-baseline-m"});
  t.Add("motion_window_px", &O::motion_window_px,
        "Search radius of motion-model matching, pixels at level 0");
  t.Add("local_window_px", &O::local_window_px, "Search radius factor of local-map matching");
  t.Add("min_motion_matches", &O::min_motion_matches,
        "Motion-model matches below which the reference keyframe is matched instead");
  t.Add("min_local_map_inliers", &O::min_local_map_inliers,
        "Local-map inliers below which tracking is lost");
  t.Add("max_frames_between_keyframes", &O::max_frames_between_keyframes,
        "Gap after which a weak frame becomes a keyframe, frames");
  t.Add("min_frames_between_keyframes", &O::min_frames_between_keyframes,
        "Gap before which only a very weak frame becomes a keyframe, frames");
  t.Add("max_local_keyframes", &O::max_local_keyframes,
        "Covisible keyframes adjusted with each new keyframe");
  t.Add("local_bundle_adjustment", &O::local_bundle_adjustment,
        "Refine the local keyframes and points at each keyframe");
  t.Add("cull_keyframes", &O::cull_keyframes,
        "Cull keyframes whose close points three other keyframes see");
  return t;
}

void OdometryOptions::Check() const {
  unsharp.Check();
  orb.Check();
  dense.Check();
  Ensure(threads >= 0 && threads <= 1024, "odometry: threads must be in [0, 1024]");
  Ensure(std::isfinite(depth_outlier_deviation) && depth_outlier_deviation >= 0,
         "odometry: depth_outlier_deviation must be >= 0");
}

OptionTable<OdometryOptions> OdometryOptions::Table() {
  using O = OdometryOptions;
  OptionTable<O> t;
  t.AddEnum(
      "backend", [](O& o) -> Backend& { return o.backend; }, kBackendNames,
      "Tracking backend: orb (ORB-SLAM2-style features and local map) or dense (OpenCV rgbd, "
      "frame to frame)");
  t.Include(
      UnsharpOptions::Table(), [](O& o) -> UnsharpOptions& { return o.unsharp; }, "unsharp.");
  t.Include(
      OrbBackendOptions::Table(), [](O& o) -> OrbBackendOptions& { return o.orb; }, "orb.");
  t.Include(
      DenseOptions::Table(), [](O& o) -> DenseOptions& { return o.dense; }, "dense.");
  t.Add("threads", &O::threads, "Worker threads (0: all cores)");
  return t;
}

namespace {

OdometryResult RunDense(const std::vector<FrameFiles>& frames, const Intrinsics& intrinsics,
                        const OdometryOptions& options, const Eigen::Isometry3d& world_from_first,
                        const std::function<void(int, int)>& progress) {
  OdometryResult result;
  const cv::Ptr<cv::rgbd::Odometry> odometry = MakeDense(intrinsics, options.dense);
  Eigen::Isometry3d world_from_cam = world_from_first;
  Eigen::Isometry3d last_motion = Eigen::Isometry3d::Identity();  // cam_k_from_cam_{k-1}.
  Frame previous;
  for (size_t i = 0; i < frames.size(); ++i) {
    Frame current = ReadFrame(frames[i], intrinsics, options);
    bool ok = true;
    if (i > 0) {
      cv::Mat rt;
      cv::Mat init(4, 4, CV_64FC1);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
          init.at<double>(r, c) = last_motion.matrix()(r, c);
      ok = odometry->compute(previous.grey, previous.depth, cv::Mat(), current.grey, current.depth,
                             cv::Mat(), rt, init);
      // rt maps points of the previous frame into the current one: cam_k_from_cam_{k-1}.
      if (ok) last_motion = ToIsometry(rt);
      world_from_cam = world_from_cam * last_motion.inverse();
    }
    result.tracked += ok;
    result.losses += !ok;
    result.trajectory.poses.push_back(MakeStampedPose(frames[i].timestamp_s, world_from_cam));
    previous = std::move(current);
    if (progress) progress(static_cast<int>(i) + 1, result.tracked);
  }
  return result;
}

// A frame read and its features extracted, ready for the tracker.
struct OrbInput {
  OrbFeatures features;
  Image depth_m;
  double extract_seconds = 0.0;
};

OrbInput PrepareOrbInput(const FrameFiles& files, const Intrinsics& k,
                         const OdometryOptions& options) {
  TrackingInput input = ReadTrackingInput(files, k, options, false);
  const auto start = std::chrono::steady_clock::now();
  OrbFeatures features = ExtractOrb(input.grey, options.orb.features);
  return {std::move(features), std::move(input.depth_m), SecondsSince(start)};
}

// The frames are read and their features extracted up to kPrefetchFrames ahead, with two or
// more threads by a worker and the tracker's thread (prefetch_queue.h): the same computation
// for each frame, so the trajectory does not change.
constexpr size_t kPrefetchFrames = 8;

OdometryResult RunOrb(const std::vector<FrameFiles>& frames, const Intrinsics& intrinsics,
                      const OdometryOptions& options, const Eigen::Isometry3d& world_from_first,
                      const std::function<void(int, int)>& progress) {
  OdometryResult result;
  OrbTracker tracker(intrinsics, options.orb, options.depth_outlier_deviation, world_from_first,
                     options.threads != 1);
  PrefetchQueue<OrbInput> queue(
      frames.size(), kPrefetchFrames,
      [&](size_t i) { return PrepareOrbInput(frames[i], intrinsics, options); },
      options.threads != 1);
  for (size_t i = 0; i < frames.size(); ++i) {
    OrbInput input = queue.Next();
    const auto start = std::chrono::steady_clock::now();
    const bool ok = tracker.Track(std::move(input.features), input.depth_m);
    result.tracking_seconds += input.extract_seconds + SecondsSince(start);
    result.tracked += ok;
    result.losses += !ok;
    if (progress) progress(static_cast<int>(i) + 1, result.tracked);
  }
  tracker.Flush();
  const std::vector<Eigen::Isometry3d> poses = tracker.WorldFromCams();
  for (size_t i = 0; i < frames.size(); ++i)
    result.trajectory.poses.push_back(MakeStampedPose(frames[i].timestamp_s, poses[i]));
  result.keyframes = tracker.KeyFrames();
  result.culled_keyframes = tracker.CulledKeyFrames();
  result.triangulated_points = tracker.TriangulatedPoints();
  result.mapping_seconds = tracker.MappingSeconds();
  result.tracking_seconds -= result.mapping_seconds;
  return result;
}

}  // namespace

OdometryResult RunOdometry(const std::vector<FrameFiles>& frames, const Intrinsics& intrinsics,
                           const OdometryOptions& options,
                           const Eigen::Isometry3d& world_from_first,
                           const std::function<void(int, int)>& progress) {
  options.Check();
  intrinsics.Check();
  Ensure(!frames.empty(), "odometry: no frames to track");
  const auto start = std::chrono::steady_clock::now();
  // orb: one of the threads prepares the next frame. OpenCV reads 0 as "no threading", -1 as
  // its default (all cores).
  int cv_threads = options.threads;
  if (options.backend == Backend::kOrb && cv_threads > 1) --cv_threads;
  const CvThreads threads(cv_threads == 0 ? -1 : cv_threads);
  OdometryResult result = options.backend == Backend::kOrb
                              ? RunOrb(frames, intrinsics, options, world_from_first, progress)
                              : RunDense(frames, intrinsics, options, world_from_first, progress);
  result.frames = static_cast<int>(frames.size());
  result.seconds = SecondsSince(start);
  return result;
}

}  // namespace codedvo::odometry
