// Depth statistics of a sequence; see depth_statistics.h.
#include "renderer/depth_statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/depth_layers.h"
#include "core/error.h"

namespace codedvo::renderer {
namespace {

constexpr double kBinWidth = 1e-3;  // In ln(depth / m).
const double kLnMin = std::log(1e-3);
const double kLnMax = std::log(1e4);
const int kBins = static_cast<int>(std::ceil((kLnMax - kLnMin) / kBinWidth));

int Bin(double depth_m) {
  const int b = static_cast<int>(std::floor((std::log(depth_m) - kLnMin) / kBinWidth));
  return std::clamp(b, 0, kBins - 1);
}

bool Valid(float d) {
  return std::isfinite(d) && d > 0.0f;
}

// {"min", "p10", "p50", "p90", "max"} of values (reordered); zeros if empty.
nlohmann::json Summary(std::vector<double> v) {
  nlohmann::json out;
  for (const auto& [name, q] : std::vector<std::pair<const char*, double>>{
           {"min", 0}, {"p10", 10}, {"p50", 50}, {"p90", 90}, {"max", 100}})
    out[name] = PercentileInPlace(&v, q);
  return out;
}

}  // namespace

double PercentileInPlace(std::vector<double>* values, double q) {
  std::vector<double>& v = *values;
  if (v.empty()) return 0.0;
  const double h = std::clamp(q, 0.0, 100.0) / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(h));
  std::nth_element(v.begin(), v.begin() + lo, v.end());
  const double v_lo = v[lo];
  const double frac = h - static_cast<double>(lo);
  if (frac == 0.0 || lo + 1 >= v.size()) return v_lo;
  const double v_hi = *std::min_element(v.begin() + lo + 1, v.end());
  return v_lo + frac * (v_hi - v_lo);
}

DepthStatistics::DepthStatistics(std::vector<double> layer_depths_m)
    : layer_depths_m_(std::move(layer_depths_m)),
      layer_counts_(layer_depths_m_.size(), 0),
      histogram_(kBins, 0) {
  if (!layer_depths_m_.empty())
    CheckDepthSamples(layer_depths_m_, "depth statistics: layer_depths_m");
}

void DepthStatistics::AddFrame(const Image& depth_m, int border_px) {
  Ensure(border_px >= 0 && 2 * border_px < depth_m.width && 2 * border_px < depth_m.height,
         "depth statistics: border_px leaves no pixel of the frame");
  std::vector<double> valid;
  valid.reserve(depth_m.PixelCount());
  for (int y = border_px; y < depth_m.height - border_px; ++y)
    for (int x = border_px; x < depth_m.width - border_px; ++x) {
      ++pixels_;
      const float d = depth_m.At(x, y, 0);
      if (!Valid(d)) continue;
      valid.push_back(d);
      ++histogram_[Bin(d)];
      if (!layer_depths_m_.empty()) ++layer_counts_[NearestLayerInInverseDepth(d, layer_depths_m_)];
      min_m_ = valid_ == 0 ? d : std::min<double>(min_m_, d);
      max_m_ = valid_ == 0 ? d : std::max<double>(max_m_, d);
      ++valid_;
    }
  FrameDepth f;
  f.valid_pixels = static_cast<int>(valid.size());
  f.p10_m = PercentileInPlace(&valid, 10);
  f.median_m = PercentileInPlace(&valid, 50);
  f.p90_m = PercentileInPlace(&valid, 90);
  frames_.push_back(f);
}

double DepthStatistics::Percentile(double q) const {
  if (valid_ == 0) return 0.0;
  if (q <= 0.0) return min_m_;
  if (q >= 100.0) return max_m_;
  const double h = std::clamp(q, 0.0, 100.0) / 100.0 * static_cast<double>(valid_ - 1);
  uint64_t before = 0;
  int b = 0;
  while (b + 1 < kBins && static_cast<double>(before + histogram_[b]) <= h)
    before += histogram_[b++];
  // Inside bin b, its count spread evenly over the bin's width in ln(depth).
  const double f = (h - static_cast<double>(before) + 0.5) / std::max<uint64_t>(histogram_[b], 1);
  const double d = std::exp(kLnMin + (b + std::clamp(f, 0.0, 1.0)) * kBinWidth);
  return std::clamp(d, min_m_, max_m_);
}

std::vector<double> DepthStatistics::LayerOccupancy() const {
  std::vector<double> out(layer_counts_.size(), 0.0);
  for (size_t k = 0; k < out.size() && valid_ > 0; ++k)
    out[k] = static_cast<double>(layer_counts_[k]) / static_cast<double>(valid_);
  return out;
}

int DepthStatistics::OccupiedLayers(double min_fraction) const {
  const std::vector<double> occupancy = LayerOccupancy();
  return static_cast<int>(std::count_if(occupancy.begin(), occupancy.end(),
                                        [&](double f) { return f >= min_fraction; }));
}

nlohmann::json DepthStatistics::ToJson() const {
  std::vector<double> medians, spreads;
  int empty = 0;
  for (const FrameDepth& f : frames_) {
    if (f.valid_pixels == 0) {
      ++empty;
      continue;
    }
    medians.push_back(f.median_m);
    spreads.push_back(f.p90_m - f.p10_m);
  }
  nlohmann::json out;
  out["frames"] = frames();
  out["frames_without_depth"] = empty;
  out["pixels"] = pixels_;
  out["valid_fraction"] = pixels_ ? static_cast<double>(valid_) / pixels_ : 0.0;
  out["depth_m"] = {{"min", valid_ ? min_m_ : 0.0},
                    {"p10", Percentile(10)},
                    {"p50", Percentile(50)},
                    {"p90", Percentile(90)},
                    {"max", valid_ ? max_m_ : 0.0}};
  out["frame_median_m"] = Summary(medians);
  out["frame_spread_m"] = Summary(spreads);
  out["layer_depths_m"] = layer_depths_m_;
  out["layer_occupancy"] = LayerOccupancy();
  out["layers_occupied"] = OccupiedLayers();
  out["layer_occupied_min_fraction"] = kOccupiedLayerFraction;
  return out;
}

Image RenderPrimaryDepth(const RayCaster& caster, const PinholeCamera& camera,
                         const Eigen::Isometry3d& world_from_cam) {
  camera.Check();
  const auto vec = [](const Eigen::Vector3d& v) {
    return scenes::Vec3f{static_cast<float>(v.x()), static_cast<float>(v.y()),
                         static_cast<float>(v.z())};
  };
  const Eigen::Matrix3d r = world_from_cam.linear();
  const scenes::Vec3f origin = vec(world_from_cam.translation());
  const scenes::Vec3f ax = vec(r.col(0)), ay = vec(r.col(1)), az = vec(r.col(2));
  Image depth(camera.RenderWidth(), camera.RenderHeight(), 1);
  for (int y = 0; y < depth.height; ++y)
    for (int x = 0; x < depth.width; ++x) {
      // The arithmetic of the path tracer's centre ray, so that the depth is the same float.
      const scenes::Vec3f d = scenes::Normalize(
          scenes::Vec3f{static_cast<float>((x - camera.RenderCx()) / camera.fx),
                        static_cast<float>((y - camera.RenderCy()) / camera.fy), 1.0f});
      const RayHit hit = caster.Intersect(origin, ax * d.x + ay * d.y + az * d.z, 0.0f,
                                          std::numeric_limits<float>::infinity());
      depth.At(x, y) = hit.hit ? hit.t * d.z : 0.0f;
    }
  return depth;
}

}  // namespace codedvo::renderer
