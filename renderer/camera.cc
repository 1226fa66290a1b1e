// Pinhole camera validation.
#include "renderer/camera.h"

#include <cmath>
#include <cstdint>

#include "core/error.h"
#include "core/limits.h"

namespace codedvo::renderer {

void PinholeCamera::Check() const {
  Ensure(width > 0 && width <= 16384, "camera: width must be in [1, 16384]");
  Ensure(height > 0 && height <= 16384, "camera: height must be in [1, 16384]");
  Ensure(std::isfinite(fx) && fx > 0, "camera: fx must be positive");
  Ensure(std::isfinite(fy) && fy > 0, "camera: fy must be positive");
  Ensure(std::isfinite(cx) && std::isfinite(cy), "camera: cx and cy must be finite");
  Ensure(guard_px >= 0 && guard_px <= 1024, "camera: guard_px must be in [0, 1024]");
  const int64_t pixels = int64_t{RenderWidth()} * RenderHeight();
  Ensure(pixels <= kMaxImagePixels,
         "camera: width x height with the guard band is " + std::to_string(RenderWidth()) + "x" +
             std::to_string(RenderHeight()) + " = " + std::to_string(pixels) +
             " pixels, above the limit of " + std::to_string(kMaxImagePixels));
}

OptionTable<PinholeCamera> PinholeCamera::Table() {
  using O = PinholeCamera;
  OptionTable<O> t;
  t.Add("width", &O::width, "Image width W, pixels (without the guard band)");
  t.Add("height", &O::height, "Image height H, pixels (without the guard band)");
  t.Add("fx", &O::fx, "Focal length along x, pixels");
  t.Add("fy", &O::fy, "Focal length along y, pixels");
  t.Add("cx", &O::cx, "Principal point x, pixels (pixel centres at integers)");
  t.Add("cy", &O::cy, "Principal point y, pixels");
  t.Add("guard_px", &O::guard_px,
        "Guard band rendered on every side, pixels (linear/ and layers/ keep it)", {"guard"});
  return t;
}

CameraIntrinsics PinholeCamera::Intrinsics() const {
  return {width, height, fx, fy, cx, cy, guard_px};
}

}  // namespace codedvo::renderer
