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
  Matrix6d cov = Matrix6d::Zero();  ///< of (normal, centre); set through set_covariance()
  /// The parts of `cov` that the residual variance needs (kept with `cov` by
  /// set_covariance): Σ_nn, Σ_nq n and nᵀ Σ_qq n.
  Eigen::Matrix3d cov_nn = Eigen::Matrix3d::Zero();
  Eigen::Vector3d cov_nq_n = Eigen::Vector3d::Zero();
  double n_cov_qq_n = 0.0;
  double min_eigen = 0.0;           ///< smallest eigenvalue of the scatter (thickness²)
  double radius = 0.0;              ///< sqrt of the largest eigenvalue
  int points = 0;
  bool valid = false;               ///< min_eigen below the planarity threshold

  /// Sets `cov` and the cached blocks (call after `normal` is set).
  void set_covariance(const Matrix6d& c);
};

/// Fits a plane to `points` (needs ≥ 3); `valid` when min_eigen < threshold.
Plane fit_plane(const std::vector<PointWithCov>& points, double planarity_threshold);

/// Signed distance of p to the plane and its variance
///   σ² = J Σ_plane Jᵀ + nᵀ Σ_p n,  J = [(p − q)ᵀ, −nᵀ],
/// evaluated as dᵀΣ_nn d − 2 dᵀΣ_nq n + nᵀΣ_qq n + nᵀΣ_p n (d = p − q) from
/// the blocks cached by Plane::set_covariance.
struct PlaneResidual {
  double distance = 0.0;
  double variance = 0.0;
};
PlaneResidual plane_residual(const Plane& plane, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov_p);
/// The plane's own part of the residual variance at offset d = p - center (plane_residual's variance less
/// the point's nᵀ Σ_p n).
[[nodiscard]] inline double plane_variance_at(const Plane& plane, const Eigen::Vector3d& d) {
  return d.dot(plane.cov_nn * d) - 2.0 * d.dot(plane.cov_nq_n) + plane.n_cov_qq_n;
}

}  // namespace hylivo::lio
