// Metric depth maps. EXR: float32 planar z-depth in metres, channel Z (or the only channel).
// PNG: uint16 code value / depth_scale (5000 for TUM / ICL-NUIM, 1000 for NYU / CodedVO).
// .npy: float32 H x W in metres. 0 means invalid in every format.
#pragma once

#include <filesystem>

#include "core/image.h"

namespace codedvo {

// Reads a one-channel depth map in metres. depth_scale applies to integer PNGs only and must be
// positive. Throws naming the file for a missing file, a PNG that is not 16-bit, or an EXR with
// several channels but no Z.
Image ReadDepth(const std::filesystem::path& path, double depth_scale);

// Writes depth in metres: .exr (channel Z, float32), .png (uint16, metres * depth_scale,
// rounded, clamped to 65535) or .npy. Atomic.
void WriteDepth(const std::filesystem::path& path, const Image& depth_m, double depth_scale);

}  // namespace codedvo
