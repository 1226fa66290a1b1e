#include "core/image.h"

#include "core/error.h"

namespace codedvo {

Image::Image(int width, int height, int channels, float fill)
    : width(width), height(height), channels(channels) {
  Ensure(width >= 0 && height >= 0 && channels >= 0, "image: negative size");
  pixels.assign(static_cast<size_t>(width) * height * channels, fill);
}

}  // namespace codedvo
