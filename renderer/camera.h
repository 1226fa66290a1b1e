// Pinhole camera and pose conventions. Intrinsics follow OpenCV / TUM: pixel (x, y) has its
// centre at image coordinates (x, y), so a camera-frame point (X, Y, Z) projects to
//   u = fx X / Z + cx,  v = fy Y / Z + cy                     (Hartley & Zisserman, eq. 6.5)
// Camera axes: x right, y down, z forward. Poses are world_from_cam in the scene's glTF world
// frame (metres, +Y up): p_world = R p_cam + t, so the identity pose looks along world +Z.
// A guard band of g pixels renders a (W + 2g) x (H + 2g) image with principal point
// (cx + g, cy + g); the optics crops it away after coding so that blur at the borders is real.
#pragma once

#include "core/option_table.h"
#include "core/sequence_folder.h"

namespace codedvo::renderer {

struct PinholeCamera {
  int width = 640;    // Image width W in pixels (without guard band).
  int height = 480;   // Image height H in pixels (without guard band).
  double fx = 481.2;  // Focal length in pixels along x (ICL-NUIM).
  double fy = 480.0;  // Focal length in pixels along y (ICL-NUIM).
  double cx = 319.5;  // Principal point x in pixels.
  double cy = 239.5;  // Principal point y in pixels.
  int guard_px = 0;   // Margin rendered on every side, cropped after coding.

  // Throws codedvo::Error naming the first field out of range (sides 1..16384, guard 0..1024,
  // the rendered frame at most kMaxImagePixels, core/limits.h).
  void Check() const;
  // Every field, one line each: JSON keys as camera.json's intrinsics, help and flags
  // (core/option_table.h).
  static OptionTable<PinholeCamera> Table();
  // Size of the rendered image, guard band included.
  int RenderWidth() const { return width + 2 * guard_px; }
  int RenderHeight() const { return height + 2 * guard_px; }
  // Principal point of the rendered (guard-padded) image.
  double RenderCx() const { return cx + guard_px; }
  double RenderCy() const { return cy + guard_px; }
  // The intrinsics as camera.json stores them (core/sequence_folder.h).
  CameraIntrinsics Intrinsics() const;
};

}  // namespace codedvo::renderer
