#pragma once
// SE(3) alignment of an estimated trajectory to ground truth (Umeyama, no
// scale), as `hylivo eval` does: the estimator's world frame is fixed by its
// own initialisation, so errors are compared after alignment.
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio::testing {

/// T such that truth ≈ T * estimate (least squares over the positions).
inline Se3 align_se3(const std::vector<Eigen::Vector3d>& estimate, const std::vector<Eigen::Vector3d>& truth) {
  Eigen::Matrix3Xd a(3, static_cast<Eigen::Index>(estimate.size()));
  Eigen::Matrix3Xd b(3, static_cast<Eigen::Index>(truth.size()));
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = estimate[i];
    b.col(static_cast<Eigen::Index>(i)) = truth[i];
  }
  return Se3::from_matrix(Eigen::umeyama(a, b, false));
}

/// Translation APE RMSE after SE(3) alignment.
inline double aligned_rmse(const std::vector<Eigen::Vector3d>& estimate, const std::vector<Eigen::Vector3d>& truth) {
  const Se3 T = align_se3(estimate, truth);
  double sum = 0.0;
  for (std::size_t i = 0; i < estimate.size(); ++i) sum += (T * estimate[i] - truth[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(std::max<std::size_t>(1, estimate.size())));
}

}  // namespace hylivo::lio::testing
