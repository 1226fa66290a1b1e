// A float image: row-major, channels interleaved (pixel (x, y) channel c at
// ((y * width + x) * channels + c)). Colour images inside the pipeline are linear radiance.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace codedvo {

struct Image {
  int width = 0;              // Pixels per row.
  int height = 0;             // Rows.
  int channels = 0;           // Interleaved channels per pixel.
  std::vector<float> pixels;  // width * height * channels values.

  Image() = default;
  // An image of the given shape, every value set to fill.
  Image(int width, int height, int channels, float fill = 0.0f);

  // Number of pixels (not values).
  size_t PixelCount() const { return static_cast<size_t>(width) * height; }
  bool Empty() const { return pixels.empty(); }
  // True when width and height match (channels may differ).
  bool SameSize(const Image& other) const { return width == other.width && height == other.height; }
  float& At(int x, int y, int c = 0) {
    return pixels[(static_cast<size_t>(y) * width + x) * channels + c];
  }
  float At(int x, int y, int c = 0) const {
    return pixels[(static_cast<size_t>(y) * width + x) * channels + c];
  }
};

// The image without a border of border_px pixels on every side (a guard band). Throws
// codedvo::Error unless 0 <= border_px and the image is wider and taller than 2 border_px.
Image CropBorder(const Image& image, int border_px);

// "WxH", as messages write sizes.
inline std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

}  // namespace codedvo
