// A textured box room rendered by exact ray casting, for odometry tests with known motion: the
// camera sits inside the box [-2, 2] x [-1.5, 1.5] x [-2, 3] m, every wall carries a smooth
// random texture (value noise over three octaves), and each frame's depth is the exact planar z
// of the wall hit, so the ground truth is known to float precision.
//
// The renderer is in synthetic_room.cc, compiled at -O2 in every build type: at the sanitizer
// build's -O1 Eigen's accessors stay calls, and rendering the room took 90 % of the odometry
// tests' time under ASan.
#pragma once

#include <filesystem>
#include <vector>

#include <Eigen/Geometry>

#include "core/image.h"
#include "core/sequence_folder.h"
#include "odometry/odometry.h"

namespace codedvo::odometry::testing {

struct RoomFrame {
  Image srgb;     // 3 channels, sRGB-encoded grey in [0, 1].
  Image depth_m;  // Planar z-depth, metres.
};

// The frame seen from world_from_cam: each pixel's colour is the mean of n x n sub-pixel
// samples rounded to 8 bits, its depth the pixel centre's planar z. Rows are split over two
// threads; the bytes do not depend on the split.
RoomFrame RenderRoom(const Eigen::Isometry3d& world_from_cam, const Intrinsics& k);

// Writes frames at poses (rgb/NNNNNN.png, depth/NNNNNN.exr) under dir; returns their files.
std::vector<FrameFiles> WriteRoomSequence(const std::filesystem::path& dir,
                                          const std::vector<Eigen::Isometry3d>& poses,
                                          const Intrinsics& k);

// A 4:3 camera with a 67 degree horizontal field of view, `width` pixels wide.
Intrinsics RoomIntrinsics(int width);

inline Intrinsics SmallIntrinsics() {
  return RoomIntrinsics(160);
}

}  // namespace codedvo::odometry::testing
