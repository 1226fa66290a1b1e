// The scene a coded-image model blurs: D depth layers (those of the PSF bank, index 0 nearest),
// each with a coverage mask M_k(p) in [0, 1] and a radiance L_k(p). Two sources:
// - an all-in-focus image I and a depth map: M_k is 1 where the depth is nearest to the bank's
//   depth k in inverse depth (defocus is linear in 1/d; PhaseCam3D, Wu et al. 2019, eq. 2) and
//   L_k = I;
// - a rendered layer stack (sequence folder layers/): fractional coverage alpha_k from the
//   renderer's sub-pixel samples and the mean radiance of the samples in layer k (NOT
//   premultiplied: the layer's contribution to the pixel is alpha_k * L_k).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/depth_layers.h"  // NearestLayerInInverseDepth: the one layer rule.
#include "core/enum_names.h"
#include "core/image.h"

namespace codedvo::optics {

// What to do with depth values that are 0, negative, NaN or infinite.
enum class InvalidDepthPolicy {
  kError,  // Throw, reporting the count.
  kFar,    // Assign to the farthest layer.
  kNear,   // Assign to the nearest layer.
};

// The policies' names (CodeFrameOptions.invalid_depth; flags and JSON).
inline constexpr EnumEntry<InvalidDepthPolicy> kInvalidDepthPolicyNames[] = {
    {InvalidDepthPolicy::kError, "error"},
    {InvalidDepthPolicy::kFar, "far"},
    {InvalidDepthPolicy::kNear, "near"}};

// Name <-> value through kInvalidDepthPolicyNames; throws "invalid_depth 'x' is not one of
// error, far, near".
inline InvalidDepthPolicy ParseInvalidDepthPolicy(const std::string& name) {
  return ParseEnum(kInvalidDepthPolicyNames, name, "invalid_depth");
}
inline std::string InvalidDepthPolicyName(InvalidDepthPolicy policy) {
  return EnumName(kInvalidDepthPolicyNames, policy);
}

// Layer index per pixel of a one-channel depth map (metres). Invalid values follow policy;
// with kError the message is "<context>: N invalid depth values (0, negative, NaN or inf) ...".
std::vector<uint16_t> AssignLayers(const Image& depth_m, const std::vector<double>& depths_m,
                                   InvalidDepthPolicy policy, const std::string& context);

class LayerScene {
 public:
  LayerScene() = default;
  // Hard layers from per-pixel labels (values < layer_count) and one RGB image shared by all
  // layers. Throws if sizes disagree or a label is out of range.
  static LayerScene FromLabels(Image radiance, std::vector<uint16_t> labels, int layer_count);
  // Fractional layers: coverage is layer-major (layer_count * W * H values), radiance is
  // layer-major RGB (layer_count * W * H * 3 values), both for a width x height image.
  static LayerScene FromLayers(int width, int height, int layer_count, std::vector<float> coverage,
                               std::vector<float> radiance);

  int width() const { return width_; }
  int height() const { return height_; }
  int layer_count() const { return layer_count_; }
  size_t PixelCount() const { return static_cast<size_t>(width_) * height_; }
  bool HasLabels() const { return !labels_.empty(); }
  bool PerLayerRadiance() const { return per_layer_radiance_; }

  // M_k(p) for pixel index p = y * width + x.
  float Mask(int k, size_t p) const {
    if (!labels_.empty()) return labels_[p] == k ? 1.0f : 0.0f;
    return coverage_[static_cast<size_t>(k) * PixelCount() + p];
  }
  // L_k(p) channel c.
  float Radiance(int k, size_t p, int c) const {
    if (!per_layer_radiance_) return radiance_[p * 3 + c];
    return radiance_[(static_cast<size_t>(k) * PixelCount() + p) * 3 + c];
  }
  // The RGB image shared by all layers (interleaved, W * H * 3), or nullptr for per-layer
  // radiance.
  const float* SharedRadiance() const { return per_layer_radiance_ ? nullptr : radiance_.data(); }
  // Layer label of pixel p (labelled scenes only).
  int Label(size_t p) const { return labels_[p]; }
  // The all-in-focus image sum_k M_k L_k (for labelled scenes, the shared image).
  Image Composite() const;

 private:
  int width_ = 0;
  int height_ = 0;
  int layer_count_ = 0;
  std::vector<uint16_t> labels_;
  std::vector<float> coverage_;
  std::vector<float> radiance_;
  bool per_layer_radiance_ = false;
};

}  // namespace codedvo::optics
