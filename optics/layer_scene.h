// The scene a coded-image model blurs: D depth layers (those of the PSF bank, index 0 nearest),
// each with a coverage mask M_k(p) in [0, 1] and a radiance L_k(p). Two representations:
// - labelled (hard layers): an all-in-focus image I and a depth map; M_k is 1 where the depth is
//   nearest to the bank's depth k in inverse depth (defocus is linear in 1/d; PhaseCam3D, Wu et
//   al. 2019, eq. 2) and L_k = I;
// - sampled (fractional layers, sequence folder layers/): per pixel only the occupied layers, each
//   a sample (layer k, coverage M_k(p), contribution M_k(p) L_k(p)), near to far. From a deep
//   layer file (core/deep_layers.h, OpenEXR's deep convention: opacity A_i and colour C_i
//   premultiplied by A_i, composited front to back) the boundary conversion is
//   M_k = T_i A_i and M_k L_k = T_i C_i with T_i = prod_{j<i} (1 - A_j).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/deep_layers.h"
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
  // Fractional layers from per-pixel samples: pixel p (= y * width + x) holds samples
  // [offsets[p], offsets[p + 1]) with layer index layers[s] (strictly increasing within a pixel),
  // coverage coverage[s] in (0, 1] and contribution M_k L_k in contribution[3 s + c]. Throws if
  // the sizes disagree or a value is out of range.
  static LayerScene FromSamples(int width, int height, int layer_count,
                                std::vector<uint32_t> offsets, std::vector<uint32_t> layers,
                                std::vector<float> coverage, std::vector<float> contribution);
  // Fractional layers from a deep layer file's samples (see the header comment). Throws if a
  // sample's layer is not below layer_count.
  static LayerScene FromDeepLayers(DeepLayers deep, int layer_count);
  // Fractional layers from dense arrays: coverage is layer-major (layer_count * W * H values),
  // radiance is layer-major RGB (layer_count * W * H * 3 values, not premultiplied). Zero
  // coverage is dropped: the result is sampled.
  static LayerScene FromLayers(int width, int height, int layer_count, std::vector<float> coverage,
                               std::vector<float> radiance);

  int width() const { return width_; }
  int height() const { return height_; }
  int layer_count() const { return layer_count_; }
  size_t PixelCount() const { return static_cast<size_t>(width_) * height_; }
  bool HasLabels() const { return !labels_.empty(); }

  // M_k(p) for pixel index p = y * width + x.
  float Mask(int k, size_t p) const {
    if (!labels_.empty()) return labels_[p] == k ? 1.0f : 0.0f;
    const long s = FindSample(k, p);
    return s < 0 ? 0.0f : coverage_[s];
  }
  // M_k(p) L_k(p), channel c.
  float Contribution(int k, size_t p, int c) const {
    if (!labels_.empty()) return labels_[p] == k ? radiance_[p * 3 + c] : 0.0f;
    const long s = FindSample(k, p);
    return s < 0 ? 0.0f : radiance_[s * 3 + c];
  }
  // L_k(p) channel c (0 where M_k(p) = 0 in a sampled scene).
  float Radiance(int k, size_t p, int c) const {
    if (!labels_.empty()) return radiance_[p * 3 + c];
    const long s = FindSample(k, p);
    return s < 0 ? 0.0f : radiance_[s * 3 + c] / coverage_[s];
  }
  // The RGB image shared by all layers (interleaved, W * H * 3), or nullptr for a sampled scene.
  const float* SharedRadiance() const { return labels_.empty() ? nullptr : radiance_.data(); }
  // Layer label of pixel p (labelled scenes only).
  int Label(size_t p) const { return labels_[p]; }
  // Sampled scenes: pixel p's samples are [SampleBegin(p), SampleEnd(p)), with layer, coverage
  // M_k and contribution M_k L_k (channel c).
  uint32_t SampleBegin(size_t p) const { return offsets_[p]; }
  uint32_t SampleEnd(size_t p) const { return offsets_[p + 1]; }
  uint32_t SampleLayer(uint32_t s) const { return sample_layers_[s]; }
  float SampleCoverage(uint32_t s) const { return coverage_[s]; }
  float SampleContribution(uint32_t s, int c) const { return radiance_[s * 3 + c]; }
  // The all-in-focus image sum_k M_k L_k (for labelled scenes, the shared image).
  Image Composite() const;

 private:
  long FindSample(int k, size_t p) const {
    for (uint32_t s = offsets_[p]; s < offsets_[p + 1]; ++s)
      if (sample_layers_[s] == static_cast<uint32_t>(k)) return s;
    return -1;
  }

  int width_ = 0;
  int height_ = 0;
  int layer_count_ = 0;
  std::vector<uint16_t> labels_;         // Labelled: layer per pixel.
  std::vector<uint32_t> offsets_;        // Sampled: W * H + 1 sample offsets.
  std::vector<uint32_t> sample_layers_;  // Sampled: layer per sample.
  std::vector<float> coverage_;          // Sampled: M_k per sample.
  std::vector<float> radiance_;  // Labelled: the shared RGB image. Sampled: M_k L_k per sample.
};

}  // namespace codedvo::optics
