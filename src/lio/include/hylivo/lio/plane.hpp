#pragma once
// Plane fit with uncertainty (VoxelMap, Yuan et al. 2022; FAST-LIVO2 §IV):
// centre q = mean of the points, normal n = eigenvector of the smallest
// eigenvalue of their scatter, and the 6×6 covariance of (n, q) propagated
// from each point's 3×3 covariance through
//   ∂n/∂p_i = U F_i,  F_i row m = (p_i − q)ᵀ (u_m u_minᵀ + u_min u_mᵀ) / (N (λ_min − λ_m)), m ≠ min
//   ∂q/∂p_i = I / N.
#include <vector>

#include <Eigen/Core>

namespace hylivo::lio {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct PointWithCov {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
};

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Matrix6d cov = Matrix6d::Zero();  ///< of (normal, centre)
  double min_eigen = 0.0;           ///< smallest eigenvalue of the scatter (thickness²)
  double radius = 0.0;              ///< sqrt of the largest eigenvalue
  int points = 0;
  bool valid = false;               ///< min_eigen below the planarity threshold
};

/// Fits a plane to `points` (needs ≥ 3); `valid` when min_eigen < threshold.
Plane fit_plane(const std::vector<PointWithCov>& points, double planarity_threshold);

/// Signed distance of p to the plane and its variance
///   σ² = J Σ_plane Jᵀ + nᵀ Σ_p n,  J = [(p − q)ᵀ, −nᵀ].
struct PlaneResidual {
  double distance = 0.0;
  double variance = 0.0;
};
PlaneResidual plane_residual(const Plane& plane, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov_p);

}  // namespace hylivo::lio
