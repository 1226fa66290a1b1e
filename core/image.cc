#include "core/image.h"

#include <string>

#include "core/error.h"

namespace codedvo {

Image::Image(int width, int height, int channels, float fill)
    : width(width), height(height), channels(channels) {
  Ensure(width >= 0 && height >= 0 && channels >= 0, "image: negative size");
  pixels.assign(static_cast<size_t>(width) * height * channels, fill);
}

Image CropBorder(const Image& image, int border_px) {
  Ensure(border_px >= 0 && image.width > 2 * border_px && image.height > 2 * border_px,
         "image: a border of " + std::to_string(border_px) + " pixels does not fit a " +
             std::to_string(image.width) + "x" + std::to_string(image.height) + " image");
  if (border_px == 0) return image;
  Image out(image.width - 2 * border_px, image.height - 2 * border_px, image.channels);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < image.channels; ++c)
        out.At(x, y, c) = image.At(x + border_px, y + border_px, c);
  return out;
}

}  // namespace codedvo
