// RGB-D odometry over frame files; see odometry.h.
#include "odometry/odometry.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/core.hpp>
#include <opencv2/rgbd.hpp>

#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "core/progress.h"
#include "odometry/depth_filter.h"

namespace codedvo::odometry {
namespace {

// Grey 8-bit image (luma of the sRGB codes, Rec. 601 weights as cv::cvtColor) after the unsharp
// mask. The 8-bit quantisation is what RgbdOdometry expects.
cv::Mat GreyImage(const Image& colour, const UnsharpOptions& unsharp) {
  Image rgb = colour;
  if (rgb.channels == 1) {
    rgb = Image(colour.width, colour.height, 3);
    for (size_t p = 0; p < colour.PixelCount(); ++p)
      for (int c = 0; c < 3; ++c)
        rgb.pixels[3 * p + c] = colour.pixels[p];
  }
  if (unsharp.enabled) rgb = UnsharpMask(rgb, unsharp);
  cv::Mat grey(rgb.height, rgb.width, CV_8UC1);
  for (int y = 0; y < rgb.height; ++y)
    for (int x = 0; x < rgb.width; ++x) {
      const float* v = &rgb.pixels[(static_cast<size_t>(y) * rgb.width + x) * 3];
      const double luma = 0.299 * v[0] + 0.587 * v[1] + 0.114 * v[2];
      grey.at<uint8_t>(y, x) =
          static_cast<uint8_t>(std::clamp(std::lround(255.0 * luma), 0L, 255L));
    }
  return grey;
}

struct Frame {
  cv::Mat grey;   // CV_8UC1.
  cv::Mat depth;  // CV_32FC1 metres, NaN where invalid (RgbdOdometry's convention).
};

Frame ReadFrame(const FrameFiles& files, const Intrinsics& k, const OdometryOptions& options) {
  const Image colour = ReadImage(files.rgb);
  Ensure(colour.channels == 1 || colour.channels == 3 || colour.channels == 4,
         files.rgb.string() + ": expected a grey or RGB image, got " +
             std::to_string(colour.channels) + " channels");
  Image rgb = colour;
  if (colour.channels == 4) {  // Drop alpha.
    rgb = Image(colour.width, colour.height, 3);
    for (size_t p = 0; p < colour.PixelCount(); ++p)
      for (int c = 0; c < 3; ++c)
        rgb.pixels[3 * p + c] = colour.pixels[4 * p + c];
  }
  Ensure(rgb.width == k.width && rgb.height == k.height,
         files.rgb.string() + ": image is " + SizeText(rgb.width, rgb.height) +
             " but the intrinsics are for " + SizeText(k.width, k.height));
  Image depth = ReadDepth(files.depth, files.depth_scale);
  Ensure(depth.SameSize(rgb), files.depth.string() + ": depth is " +
                                  SizeText(depth.width, depth.height) + " but its colour image " +
                                  files.rgb.string() + " is " + SizeText(rgb.width, rgb.height));
  size_t valid = 0;
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.At(x, y);
      if (std::isnan(z) || z < 0.0f)  // The message is built only here: it costs a printf.
        throw Error(files.depth.string() + ": depth at (" + std::to_string(x) + ", " +
                    std::to_string(y) + ") is " + std::to_string(z) + " (NaN or negative)");
      if (!std::isfinite(z)) depth.At(x, y) = 0.0f;  // +inf: no return, as 0.
      valid += z > 0.0f && std::isfinite(z);
    }
  Ensure(valid > 0, files.depth.string() + ": no valid depth pixel (all zero)");
  if (options.depth_outlier_deviation > 0)
    depth = RejectDepthOutliers(depth, options.depth_outlier_deviation);
  Frame f;
  f.grey = GreyImage(rgb, options.unsharp);
  f.depth = cv::Mat(depth.height, depth.width, CV_32FC1);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      const float z = depth.At(x, y);
      f.depth.at<float>(y, x) = z > 0.0f ? z : std::numeric_limits<float>::quiet_NaN();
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

void OdometryOptions::Check() const {
  unsharp.Check();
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
      "Tracking backend: dense (OpenCV rgbd, frame to frame)");
  t.Include(
      UnsharpOptions::Table(), [](O& o) -> UnsharpOptions& { return o.unsharp; }, "unsharp.");
  t.Include(
      DenseOptions::Table(), [](O& o) -> DenseOptions& { return o.dense; }, "dense.");
  t.Add("threads", &O::threads, "Worker threads (0: all cores)");
  return t;
}

OdometryResult RunOdometry(const std::vector<FrameFiles>& frames, const Intrinsics& intrinsics,
                           const OdometryOptions& options,
                           const Eigen::Isometry3d& world_from_first,
                           const std::function<void(int, int)>& progress) {
  options.Check();
  intrinsics.Check();
  Ensure(!frames.empty(), "odometry: no frames to track");
  const auto start = std::chrono::steady_clock::now();
  const CvThreads threads(options.threads);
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
  result.frames = static_cast<int>(frames.size());
  result.seconds = SecondsSince(start);
  return result;
}

}  // namespace codedvo::odometry
