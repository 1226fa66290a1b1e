#include "core/depth_io.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/image_io.h"

namespace codedvo {

Image ReadDepth(const std::filesystem::path& path, double depth_scale) {
  Ensure(depth_scale > 0, path.string() + ": depth scale must be positive");
  ImageFileInfo info;
  Image raw = ReadImage(path, &info);
  const std::string ext = LowerExtension(path);
  if (ext == ".exr" && raw.channels > 1) {
    return SelectChannels(raw, info, {"Z"}, path);
  }
  if (raw.channels != 1) {
    ThrowFileError(path, "depth must have one channel, found " + std::to_string(raw.channels));
  }
  if (ext == ".png") {
    if (info.bits_per_channel != 16) {
      ThrowFileError(path, "depth PNG must be 16-bit, found " +
                               std::to_string(info.bits_per_channel) + "-bit");
    }
    const double to_m = 65535.0 / depth_scale;
    for (float& v : raw.pixels)
      v = static_cast<float>(std::round(v * 65535.0) / 65535.0 * to_m);
  }
  return raw;
}

void WriteDepth(const std::filesystem::path& path, const Image& depth_m, double depth_scale) {
  Ensure(depth_m.channels == 1, path.string() + ": depth must have one channel");
  const std::string ext = LowerExtension(path);
  if (ext == ".png") {
    Image coded(depth_m.width, depth_m.height, 1);
    for (size_t i = 0; i < coded.pixels.size(); ++i) {
      const double v = std::isfinite(depth_m.pixels[i]) ? depth_m.pixels[i] * depth_scale : 0.0;
      coded.pixels[i] = static_cast<float>(std::clamp(std::round(v), 0.0, 65535.0) / 65535.0);
    }
    ImageWriteOptions options;
    options.png_bits = 16;
    WriteImage(path, coded, options);
    return;
  }
  ImageWriteOptions options;
  options.channel_names = {"Z"};
  WriteImage(path, depth_m, options);
}

}  // namespace codedvo
