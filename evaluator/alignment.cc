#include "evaluator/alignment.h"

#include <limits>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "core/error.h"

namespace codedvo {

Similarity3 UmeyamaAlignment(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y,
                             bool with_scale) {
  Ensure(x.cols() == y.cols() && x.cols() > 0, "alignment: point sets must be non-empty and equal");
  const double n = static_cast<double>(x.cols());
  const Eigen::Vector3d mean_x = x.rowwise().mean();  // eq. 34
  const Eigen::Vector3d mean_y = y.rowwise().mean();  // eq. 35
  const Eigen::Matrix3Xd xc = x.colwise() - mean_x;
  const Eigen::Matrix3Xd yc = y.colwise() - mean_y;
  const double sigma_x = xc.squaredNorm() / n;               // eq. 36
  const Eigen::Matrix3d cov_xy = (yc * xc.transpose()) / n;  // eq. 38
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  int rank = 0;
  for (int i = 0; i < 3; ++i)
    rank += d[i] > std::numeric_limits<double>::epsilon();
  if (rank < 2) {
    throw Error(
        "alignment: degenerate covariance rank, Umeyama alignment is not possible (need at "
        "least three matched positions that are not collinear)");
  }
  Eigen::Matrix3d s = Eigen::Matrix3d::Identity();  // eq. 43
  const Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  if (u.determinant() * v.determinant() < 0.0) s(2, 2) = -1;
  Similarity3 result;
  result.rotation = u * s * v.transpose();                                   // eq. 40
  result.scale = with_scale ? (d.asDiagonal() * s).trace() / sigma_x : 1.0;  // eq. 42
  result.translation = mean_y - result.scale * (result.rotation * mean_x);   // eq. 41
  return result;
}

}  // namespace codedvo
