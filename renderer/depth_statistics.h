// Depth statistics of a rendered sequence, for its run record (render.json): which depths a
// sequence shows and how much of a PSF bank's depth range it fills, so that a sequence that only
// looks at walls is visible before anyone trains on it.
// - Percentiles interpolate linearly between order statistics (numpy.percentile's default,
//   Hyndman & Fan 1996 type 7): of n sorted values v, the q-th is at h = q / 100 (n - 1),
//   v[floor h] + (h - floor h) (v[floor h + 1] - v[floor h]).
// - Per frame they are exact, over the frame's valid pixels; the spread of a frame is
//   p90 - p10.
// - Over all pixels of the sequence they come from a histogram in ln(depth) with bins 1e-3 wide
//   (1 mm to 10 km), the count of a bin spread evenly over it: within 0.1 % of the order
//   statistic at floor(h) or ceil(h) (of the exact value where pixels are dense, as in images);
//   the 0th and 100th are the exact minimum and maximum.
// - Layer occupancy: the fraction of all valid pixels that NearestLayerInInverseDepth
//   (core/depth_layers.h, the rule of layers/ and of the optics) assigns to each depth sample.
// A pixel is valid when its depth is finite and positive (0 is a miss in RenderedFrame).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "core/image.h"
#include "renderer/camera.h"
#include "renderer/ray_caster.h"

namespace codedvo::renderer {

// Depth figures of one frame, over its valid pixels (all 0 when it has none).
struct FrameDepth {
  int valid_pixels = 0;   // Pixels with finite, positive depth.
  double p10_m = 0.0;     // 10th percentile.
  double median_m = 0.0;  // 50th percentile.
  double p90_m = 0.0;     // 90th percentile.
};

// A layer counts as occupied in ToJson's "layers_occupied" when it holds at least this fraction
// of the valid pixels of the sequence.
constexpr double kOccupiedLayerFraction = 1e-3;

class DepthStatistics {
 public:
  // layer_depths_m: the PSF bank's depth samples for the occupancy (strictly increasing, as
  // CheckDepthSamples requires; empty: no occupancy). Throws codedvo::Error otherwise.
  explicit DepthStatistics(std::vector<double> layer_depths_m = {});

  // Adds one frame of planar depth in metres (channel 0 is read), leaving out border_px pixels
  // on every side (a guard band). Throws codedvo::Error if the border leaves no pixel.
  void AddFrame(const Image& depth_m, int border_px = 0);

  int frames() const { return static_cast<int>(frames_.size()); }
  const std::vector<FrameDepth>& per_frame() const { return frames_; }
  uint64_t pixels() const { return pixels_; }
  uint64_t valid_pixels() const { return valid_; }
  const std::vector<double>& layer_depths_m() const { return layer_depths_m_; }

  // The q-th percentile (q in [0, 100]) of the depth of all valid pixels added; 0 if none.
  double Percentile(double q) const;
  // Per layer of layer_depths_m, the fraction of all valid pixels assigned to it (sums to 1).
  std::vector<double> LayerOccupancy() const;
  // Layers holding at least min_fraction of the valid pixels.
  int OccupiedLayers(double min_fraction = kOccupiedLayerFraction) const;

  // The run-record object described in renderer/README.md ("frames", "valid_fraction",
  // "depth_m", "frame_median_m", "frame_spread_m", "layer_depths_m", "layer_occupancy", ...).
  nlohmann::json ToJson() const;

 private:
  std::vector<double> layer_depths_m_;
  std::vector<uint64_t> layer_counts_;
  std::vector<uint64_t> histogram_;  // Counts per ln(depth) bin.
  std::vector<FrameDepth> frames_;
  uint64_t pixels_ = 0;
  uint64_t valid_ = 0;
  double min_m_ = 0.0;
  double max_m_ = 0.0;
};

// The q-th percentile (type 7, above) of values; reorders them. 0 for an empty vector.
double PercentileInPlace(std::vector<double>* values, double q);

// Planar depth of the first hit of the ray through every pixel centre of the (guard-padded)
// image, 0 on a miss: RenderedFrame::depth_m bit for bit, from primary rays alone (a fast
// depth-only render for statistics and tests).
Image RenderPrimaryDepth(const RayCaster& caster, const PinholeCamera& camera,
                         const Eigen::Isometry3d& world_from_cam);

}  // namespace codedvo::renderer
