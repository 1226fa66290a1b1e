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
  for (size_t p = 0; p < labels.size(); ++p) {
    const float d = depth_m.pixels[p];
    if (!std::isfinite(d) || d <= 0) {
      ++invalid;
      labels[p] = policy == InvalidDepthPolicy::kNear ? 0 : far;
      continue;
    }
    labels[p] = static_cast<uint16_t>(NearestLayerInInverseDepth(d, depths_m));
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
  for (uint16_t label : labels)
    Ensure(label < layer_count, "layer scene: label " + std::to_string(label) + " out of range");
  LayerScene scene;
  scene.width_ = radiance.width;
  scene.height_ = radiance.height;
  scene.layer_count_ = layer_count;
  scene.labels_ = std::move(labels);
  scene.radiance_ = std::move(radiance.pixels);
  return scene;
}

LayerScene LayerScene::FromLayers(int width, int height, int layer_count,
                                  std::vector<float> coverage, std::vector<float> radiance) {
  Ensure(width > 0 && height > 0 && layer_count >= 1, "layer scene: bad size");
  const size_t n = static_cast<size_t>(width) * height * layer_count;
  Ensure(coverage.size() == n, "layer scene: coverage has the wrong size");
  Ensure(radiance.size() == n * 3, "layer scene: layer radiance has the wrong size");
  LayerScene scene;
  scene.width_ = width;
  scene.height_ = height;
  scene.layer_count_ = layer_count;
  scene.coverage_ = std::move(coverage);
  scene.radiance_ = std::move(radiance);
  scene.per_layer_radiance_ = true;
  return scene;
}

Image LayerScene::Composite() const {
  Image image(width_, height_, 3);
  if (!per_layer_radiance_) {
    image.pixels = radiance_;
    return image;
  }
  for (int k = 0; k < layer_count_; ++k) {
    for (size_t p = 0; p < PixelCount(); ++p) {
      const float m = Mask(k, p);
      if (m == 0) continue;
      for (int c = 0; c < 3; ++c)
        image.pixels[p * 3 + c] += m * Radiance(k, p, c);
    }
  }
  return image;
}

}  // namespace codedvo::optics
