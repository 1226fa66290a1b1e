// The textured box room of synthetic_room.h: value-noise walls, exact ray casting.
#include "tests/odometry/synthetic_room.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <thread>

#include "core/depth_io.h"
#include "core/image_io.h"

namespace codedvo::odometry::testing {
namespace {

double Hash01(int64_t x, int64_t y, int64_t wall) {
  uint64_t h = static_cast<uint64_t>(x) * 0x9E3779B97F4A7C15ull ^
               static_cast<uint64_t>(y) * 0xC2B2AE3D27D4EB4Full ^
               static_cast<uint64_t>(wall) * 0x165667B19E3779F9ull;
  h ^= h >> 31;
  h *= 0xBF58476D1CE4E5B9ull;
  h ^= h >> 29;
  return static_cast<double>(h >> 11) / 9007199254740992.0;
}

// Bilinear value noise of cell size `cell` metres at wall coordinates (u, v).
double ValueNoise(double u, double v, double cell, int wall) {
  const double fu = u / cell, fv = v / cell;
  const int64_t iu = static_cast<int64_t>(std::floor(fu)),
                iv = static_cast<int64_t>(std::floor(fv));
  const double a = fu - iu, b = fv - iv;
  const double sa = a * a * (3 - 2 * a), sb = b * b * (3 - 2 * b);  // Smoothstep: C1 texture.
  const double v00 = Hash01(iu, iv, wall), v10 = Hash01(iu + 1, iv, wall);
  const double v01 = Hash01(iu, iv + 1, wall), v11 = Hash01(iu + 1, iv + 1, wall);
  return (v00 * (1 - sa) + v10 * sa) * (1 - sb) + (v01 * (1 - sa) + v11 * sa) * sb;
}

// Grey level in [0.05, 0.95] of wall `wall` at wall coordinates (u, v) metres.
double WallTexture(double u, double v, int wall) {
  const double t = 0.5 * ValueNoise(u, v, 0.15, wall) + 0.3 * ValueNoise(u, v, 0.06, wall + 8) +
                   0.2 * ValueNoise(u, v, 0.025, wall + 16);
  return std::clamp(0.5 + 1.6 * (t - 0.5), 0.05, 0.95);  // Value noise bunches near 0.5.
}

// Distance along unit-z direction d_cam (camera frame) from the camera to the room's wall, and
// the wall's grey level there.
double CastRoom(const Eigen::Isometry3d& world_from_cam, const Eigen::Vector3d& d_cam,
                double* grey) {
  const Eigen::Vector3d lo(-2, -1.5, -2), hi(2, 1.5, 3);
  const Eigen::Vector3d o = world_from_cam.translation(), d = world_from_cam.linear() * d_cam;
  double t = 1e30;
  int axis = 0, side = 0;
  for (int a = 0; a < 3; ++a) {
    if (std::fabs(d[a]) < 1e-12) continue;
    const double ta = ((d[a] > 0 ? hi[a] : lo[a]) - o[a]) / d[a];
    if (ta > 0 && ta < t) {
      t = ta;
      axis = a;
      side = d[a] > 0;
    }
  }
  const Eigen::Vector3d p = o + t * d;
  *grey = WallTexture(p[(axis + 1) % 3], p[(axis + 2) % 3], 2 * axis + side);
  return t;
}

// Row y of the frame. Colour: the mean of n x n sub-pixel samples (a camera's pixel integrates;
// point samples of the texture would alias from frame to frame), rounded to 8 bits like the
// PNGs the odometry reads. Depth: the pixel centre's planar z (d_cam has z = 1, so z is the
// distance parameter).
void RenderRoomRow(const Eigen::Isometry3d& world_from_cam, const Intrinsics& k, int y, int n,
                   RoomFrame* f) {
  const double step = 1.0 / n, first = -0.5 + 0.5 * step;
  for (int x = 0; x < k.width; ++x) {
    double grey = 0, sum = 0;
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx) {
        const Eigen::Vector3d d((x + first + step * sx - k.cx) / k.fx,
                                (y + first + step * sy - k.cy) / k.fy, 1.0);
        CastRoom(world_from_cam, d, &grey);
        sum += grey;
      }
    const Eigen::Vector3d centre((x - k.cx) / k.fx, (y - k.cy) / k.fy, 1.0);
    f->depth_m.At(x, y) = static_cast<float>(CastRoom(world_from_cam, centre, &grey));
    const float code = static_cast<float>(std::round(sum / (n * n) * 255.0) / 255.0);
    for (int c = 0; c < 3; ++c)
      f->srgb.At(x, y, c) = code;
  }
}

}  // namespace

// Rows are split over two threads; each pixel is computed alone, so the bytes do not change.
// n x n samples per pixel: 4 x 4 at 160x120, where pixels are large; 2 x 2 is plenty at 640x480
// and a quarter of the time (it matters under the sanitizers).
RoomFrame RenderRoom(const Eigen::Isometry3d& world_from_cam, const Intrinsics& k) {
  RoomFrame f{Image(k.width, k.height, 3), Image(k.width, k.height, 1)};
  const int n = k.width >= 640 ? 2 : 4;
  auto rows = [&](int first, int step) {
    for (int y = first; y < k.height; y += step)
      RenderRoomRow(world_from_cam, k, y, n, &f);
  };
  std::thread other(rows, 1, 2);
  rows(0, 2);
  other.join();
  return f;
}

std::vector<FrameFiles> WriteRoomSequence(const std::filesystem::path& dir,
                                          const std::vector<Eigen::Isometry3d>& poses,
                                          const Intrinsics& k) {
  std::filesystem::create_directories(dir / "rgb");
  std::filesystem::create_directories(dir / "depth");
  std::vector<FrameFiles> files;
  for (size_t i = 0; i < poses.size(); ++i) {
    const RoomFrame f = RenderRoom(poses[i], k);
    const std::string stem = FrameStem(static_cast<int>(i));
    FrameFiles frame;
    frame.timestamp_s = i / 30.0;
    frame.rgb = dir / "rgb" / (stem + ".png");
    frame.depth = dir / "depth" / (stem + ".exr");
    WriteImage(frame.rgb, f.srgb);
    WriteDepth(frame.depth, f.depth_m, 1.0);
    files.push_back(frame);
  }
  return files;
}

Intrinsics RoomIntrinsics(int width) {
  Intrinsics k;
  k.width = width;
  k.height = width * 3 / 4;
  k.fx = k.fy = 0.75 * width;
  k.cx = (k.width - 1) / 2.0;
  k.cy = (k.height - 1) / 2.0;
  return k;
}

}  // namespace codedvo::odometry::testing
