// Least-squares similarity alignment of point sets: Umeyama, "Least-squares estimation of
// transformation parameters between two point patterns", IEEE PAMI 13(4), 1991, eqs. 34-43,
// implemented as evo's geometry.umeyama_alignment (same variance, covariance, SVD sign fix and
// degeneracy test) so that aligned errors agree with evo_ape -a / -as.
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/enum_names.h"

namespace codedvo {

// y ~ scale * rotation * x + translation.
struct Similarity3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // Metres.
  double scale = 1.0;

  Eigen::Vector3d Apply(const Eigen::Vector3d& x) const {
    return scale * (rotation * x) + translation;
  }
};

// How an estimate is aligned onto the reference before errors are taken.
enum class AlignmentMode { kNone, kSe3, kSim3 };

// The modes' names (AteOptions.align, RpeOptions.align; flags and run records).
inline constexpr EnumEntry<AlignmentMode> kAlignmentModeNames[] = {
    {AlignmentMode::kNone, "none"}, {AlignmentMode::kSe3, "se3"}, {AlignmentMode::kSim3, "sim3"}};

// Name <-> value through kAlignmentModeNames; throws "align 'x' is not one of none, se3, sim3".
inline AlignmentMode ParseAlignmentMode(const std::string& name) {
  return ParseEnum(kAlignmentModeNames, name, "align");
}
inline std::string AlignmentModeName(AlignmentMode mode) {
  return EnumName(kAlignmentModeNames, mode);
}

// The similarity (scale fixed to 1 unless with_scale) minimising sum_i |y_i - (s R x_i + t)|^2
// (eqs. 40-42). x, y: 3 x n, same n >= 1. Throws codedvo::Error when the covariance has rank < 2
// (fewer than three non-collinear points), as evo does.
Similarity3 UmeyamaAlignment(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y, bool with_scale);

}  // namespace codedvo
