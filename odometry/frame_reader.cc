// Reading and checking one odometry frame; see frame_reader.h.
#include "odometry/frame_reader.h"

#include <algorithm>
#include <cmath>

#include "core/depth_io.h"
#include "core/error.h"
#include "core/image_io.h"
#include "odometry/depth_filter.h"
#include "odometry/unsharp_mask.h"

namespace codedvo::odometry {
namespace {

// The colour as 3-channel sRGB (grey replicated, alpha dropped).
Image ToRgb(Image colour) {
  if (colour.channels == 3) return colour;
  Image rgb(colour.width, colour.height, 3);
  for (size_t p = 0; p < colour.PixelCount(); ++p)
    for (int c = 0; c < 3; ++c)
      rgb.pixels[3 * p + c] = colour.pixels[colour.channels * p + (colour.channels == 1 ? 0 : c)];
  return rgb;
}

GreyImage Luma(const Image& rgb) {
  GreyImage grey{rgb.width, rgb.height, std::vector<uint8_t>(rgb.PixelCount())};
  for (size_t p = 0; p < rgb.PixelCount(); ++p)
    grey.pixels[p] = LumaCode(&rgb.pixels[3 * p]);
  return grey;
}

// Checks the depth values (NaN or negative: an error; +inf: no return) and counts the valid.
void CheckDepthValues(const FrameFiles& files, Image* depth) {
  size_t valid = 0;
  for (int y = 0; y < depth->height; ++y)
    for (int x = 0; x < depth->width; ++x) {
      const float z = depth->At(x, y);
      if (std::isnan(z) || z < 0.0f)  // The message is built only here: it costs a printf.
        throw Error(files.depth.string() + ": depth at (" + std::to_string(x) + ", " +
                    std::to_string(y) + ") is " + std::to_string(z) + " (NaN or negative)");
      if (!std::isfinite(z)) depth->At(x, y) = 0.0f;
      valid += z > 0.0f && std::isfinite(z);
    }
  Ensure(valid > 0, files.depth.string() + ": no valid depth pixel (all zero)");
}

}  // namespace

TrackingInput ReadTrackingInput(const FrameFiles& files, const Intrinsics& k,
                                const OdometryOptions& options, bool repair_depth) {
  Image colour = ReadImage(files.rgb);
  Ensure(colour.channels == 1 || colour.channels == 3 || colour.channels == 4,
         files.rgb.string() + ": expected a grey or RGB image, got " +
             std::to_string(colour.channels) + " channels");
  Ensure(colour.width == k.width && colour.height == k.height,
         files.rgb.string() + ": image is " + SizeText(colour.width, colour.height) +
             " but the intrinsics are for " + SizeText(k.width, k.height));
  TrackingInput input;
  input.depth_m = ReadDepth(files.depth, files.depth_scale);
  Ensure(input.depth_m.SameSize(colour), files.depth.string() + ": depth is " +
                                             SizeText(input.depth_m.width, input.depth_m.height) +
                                             " but its colour image " + files.rgb.string() +
                                             " is " + SizeText(colour.width, colour.height));
  CheckDepthValues(files, &input.depth_m);
  if (repair_depth && options.depth_outlier_deviation > 0)
    input.depth_m = RejectDepthOutliers(input.depth_m, options.depth_outlier_deviation);
  const Image rgb = ToRgb(std::move(colour));
  if (options.unsharp.enabled)
    input.grey = {rgb.width, rgb.height, UnsharpLuma(rgb, options.unsharp)};
  else
    input.grey = Luma(rgb);
  return input;
}

}  // namespace codedvo::odometry
