#include "optics/layer_scene.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace codedvo::optics {

std::vector<uint16_t> AssignLayers(const Image& depth_m, const std::vector<double>& depths_m,
                                   InvalidDepthPolicy policy, const std::string& context) {
  Ensure(depth_m.channels == 1, context + ": depth must have one channel");
  Ensure(!depths_m.empty() && depths_m.size() <= 65535, context + ": bad number of layers");
  std::vector<uint16_t> labels(depth_m.PixelCount());
  const uint16_t far = static_cast<uint16_t>(depths_m.size() - 1);
  size_t invalid = 0;
  const InverseDepthLayers layers(depths_m);
  for (size_t p = 0; p < labels.size(); ++p) {
    const float d = depth_m.pixels[p];
    if (!std::isfinite(d) || d <= 0) {
      ++invalid;
      labels[p] = policy == InvalidDepthPolicy::kNear ? 0 : far;
      continue;
    }
    labels[p] = static_cast<uint16_t>(layers.Nearest(d));
  }
  if (invalid > 0 && policy == InvalidDepthPolicy::kError) {
    throw Error(context + ": " + std::to_string(invalid) + " of " + std::to_string(labels.size()) +
                " depth values are invalid (0, negative, NaN or inf); set invalid_depth to "
                "far or near to map them");
  }
  return labels;
}

LayerScene LayerScene::FromLabels(Image radiance, std::vector<uint16_t> labels, int layer_count) {
  Ensure(radiance.channels == 3, "layer scene: radiance must have 3 channels");
  Ensure(labels.size() == radiance.PixelCount(), "layer scene: labels and image sizes differ");
  Ensure(layer_count >= 1 && layer_count <= 65535, "layer scene: bad layer count");
  for (uint16_t label : labels) {  // The message only on failure: this runs per pixel.
    if (label >= layer_count)
      throw Error("layer scene: label " + std::to_string(label) + " out of range");
  }
  LayerScene scene;
  scene.width_ = radiance.width;
  scene.height_ = radiance.height;
  scene.layer_count_ = layer_count;
  scene.labels_ = std::move(labels);
  scene.radiance_ = std::move(radiance.pixels);
  return scene;
}

LayerScene LayerScene::FromSamples(int width, int height, int layer_count,
                                   std::vector<uint32_t> offsets, std::vector<uint32_t> layers,
                                   std::vector<float> coverage, std::vector<float> contribution) {
  Ensure(width > 0 && height > 0 && layer_count >= 1, "layer scene: bad size");
  const size_t pixels = static_cast<size_t>(width) * height, n = layers.size();
  Ensure(offsets.size() == pixels + 1 && offsets.front() == 0 && offsets.back() == n,
         "layer scene: sample offsets do not span the samples");
  Ensure(coverage.size() == n && contribution.size() == 3 * n,
         "layer scene: per-sample arrays have different lengths");
  for (size_t p = 0; p < pixels; ++p) {
    if (offsets[p] > offsets[p + 1]) throw Error("layer scene: sample offsets decrease");
    for (uint32_t s = offsets[p]; s < offsets[p + 1]; ++s) {
      const bool ok = layers[s] < static_cast<uint32_t>(layer_count) &&
                      (s == offsets[p] || layers[s] > layers[s - 1]) && coverage[s] > 0.0f &&
                      coverage[s] <= 1.0f && std::isfinite(contribution[3 * s]) &&
                      std::isfinite(contribution[3 * s + 1]) &&
                      std::isfinite(contribution[3 * s + 2]);
      if (!ok)
        throw Error("layer scene: pixel " + std::to_string(p) + " sample " +
                    std::to_string(s - offsets[p]) +
                    ": layer out of range or not increasing, coverage outside (0, 1] or "
                    "non-finite radiance");
    }
  }
  LayerScene scene;
  scene.width_ = width;
  scene.height_ = height;
  scene.layer_count_ = layer_count;
  scene.offsets_ = std::move(offsets);
  scene.sample_layers_ = std::move(layers);
  scene.coverage_ = std::move(coverage);
  scene.radiance_ = std::move(contribution);
  return scene;
}

LayerScene LayerScene::FromDeepLayers(DeepLayers deep, int layer_count) {
  // M_k = T_i A_i and M_k L_k = T_i C_i, in place; samples hidden behind an opaque one (T_i = 0)
  // vanish.
  std::vector<uint32_t>& offsets = deep.sample_offsets;
  uint32_t kept = 0, begin = 0;
  for (size_t p = 0; p + 1 < offsets.size(); ++p) {
    const uint32_t end = offsets[p + 1];
    float t = 1.0f;  // Transmittance of the nearer samples.
    for (uint32_t s = begin; s < end; ++s) {
      const float a = deep.alpha[s], coverage = t * a;
      if (coverage > 0.0f) {
        deep.layer[kept] = deep.layer[s];
        deep.alpha[kept] = std::min(coverage, 1.0f);
        for (int c = 0; c < 3; ++c)
          deep.rgb[3 * kept + c] = t * deep.rgb[3 * s + c];
        ++kept;
      }
      t *= 1.0f - a;
    }
    offsets[p + 1] = kept;
    begin = end;
  }
  deep.layer.resize(kept);
  deep.alpha.resize(kept);
  deep.rgb.resize(3 * static_cast<size_t>(kept));
  return FromSamples(deep.width, deep.height, layer_count, std::move(offsets),
                     std::move(deep.layer), std::move(deep.alpha), std::move(deep.rgb));
}

LayerScene LayerScene::FromLayers(int width, int height, int layer_count,
                                  std::vector<float> coverage, std::vector<float> radiance) {
  Ensure(width > 0 && height > 0 && layer_count >= 1, "layer scene: bad size");
  const size_t pixels = static_cast<size_t>(width) * height, n = pixels * layer_count;
  Ensure(coverage.size() == n, "layer scene: coverage has the wrong size");
  Ensure(radiance.size() == n * 3, "layer scene: layer radiance has the wrong size");
  std::vector<uint32_t> offsets(pixels + 1, 0), layers;
  std::vector<float> kept, contribution;
  for (size_t p = 0; p < pixels; ++p) {
    for (int k = 0; k < layer_count; ++k) {
      const size_t i = static_cast<size_t>(k) * pixels + p;
      if (!(coverage[i] >= 0.0f && coverage[i] <= 1.0f))
        throw Error("layer scene: coverage outside [0, 1] at pixel " + std::to_string(p));
      if (coverage[i] == 0.0f) continue;
      layers.push_back(static_cast<uint32_t>(k));
      kept.push_back(coverage[i]);
      for (int c = 0; c < 3; ++c)
        contribution.push_back(coverage[i] * radiance[i * 3 + c]);
    }
    offsets[p + 1] = static_cast<uint32_t>(layers.size());
  }
  return FromSamples(width, height, layer_count, std::move(offsets), std::move(layers),
                     std::move(kept), std::move(contribution));
}

Image LayerScene::Composite() const {
  Image image(width_, height_, 3);
  if (!labels_.empty()) {
    image.pixels = radiance_;
    return image;
  }
  for (size_t p = 0; p < PixelCount(); ++p)
    for (uint32_t s = offsets_[p]; s < offsets_[p + 1]; ++s)
      for (int c = 0; c < 3; ++c)
        image.pixels[p * 3 + c] += radiance_[s * 3 + c];
  return image;
}

}  // namespace codedvo::optics
