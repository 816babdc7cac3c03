#include <hylivo/lio/plane.hpp>

#include <array>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace hylivo::lio {

void Plane::set_covariance(const Matrix6d& c) {
  cov = c;
  cov_nn = c.topLeftCorner<3, 3>();
  cov_nq_n = c.topRightCorner<3, 3>() * normal;
  n_cov_qq_n = normal.dot(c.bottomRightCorner<3, 3>() * normal);
}

Plane fit_plane(const std::vector<PointWithCov>& points, double planarity_threshold) {
  Plane plane;
  const auto n = static_cast<double>(points.size());
  plane.points = static_cast<int>(points.size());
  if (points.size() < 3) return plane;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_ppt = Eigen::Matrix3d::Zero();
  for (const PointWithCov& pc : points) {
    sum += pc.p;
    sum_ppt += pc.p * pc.p.transpose();
  }
  plane.center = sum / n;
  const Eigen::Matrix3d scatter = sum_ppt / n - plane.center * plane.center.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
  const Eigen::Vector3d lambda = es.eigenvalues();  // ascending
  const Eigen::Matrix3d U = es.eigenvectors();
  plane.normal = U.col(0);
  plane.min_eigen = lambda(0);
  plane.radius = std::sqrt(std::max(0.0, lambda(2)));
  plane.valid = lambda(0) < planarity_threshold;
  if (!plane.valid) return plane;
  // With J_i = [U F_i; I/N] the covariance Σ J_i Σ_i J_iᵀ has the blocks
  //   Σ_nn = U (Σ F_i Σ_i F_iᵀ) Uᵀ,  Σ_nq = U (Σ F_i Σ_i) / N,  Σ_qq = (Σ Σ_i) / N²,
  // accumulated here without forming the 6×3 J_i (row 0 of F_i is zero).
  Eigen::Matrix3d sum_fsf = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d sum_fs = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d sum_s = Eigen::Matrix3d::Zero();
  std::array<double, 2> inv_gap{};  // 1 / (N (λ_0 − λ_m)) for m = 1, 2; 0 for a degenerate gap
  for (int m = 1; m < 3; ++m) {
    const double gap = lambda(0) - lambda(m);
    inv_gap[static_cast<std::size_t>(m - 1)] = std::abs(gap) < 1e-12 ? 0.0 : 1.0 / (n * gap);
  }
  const Eigen::Matrix3d Q1 = U.col(1) * U.col(0).transpose() + U.col(0) * U.col(1).transpose();
  const Eigen::Matrix3d Q2 = U.col(2) * U.col(0).transpose() + U.col(0) * U.col(2).transpose();
  for (const PointWithCov& pc : points) {
    const Eigen::Vector3d d = pc.p - plane.center;
    Eigen::Matrix<double, 2, 3> F;
    F.row(0) = inv_gap[0] * (d.transpose() * Q1);
    F.row(1) = inv_gap[1] * (d.transpose() * Q2);
    const Eigen::Matrix<double, 2, 3> FS = F * pc.cov;
    sum_fsf.bottomRightCorner<2, 2>().noalias() += FS * F.transpose();
    sum_fs.bottomRows<2>() += FS;
    sum_s += pc.cov;
  }
  Matrix6d cov;
  cov.topLeftCorner<3, 3>() = U * sum_fsf * U.transpose();
  cov.topRightCorner<3, 3>() = U * sum_fs / n;
  cov.bottomLeftCorner<3, 3>() = cov.topRightCorner<3, 3>().transpose();
  cov.bottomRightCorner<3, 3>() = sum_s / (n * n);
  plane.set_covariance(cov);
  return plane;
}

PlaneResidual plane_residual(const Plane& plane, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov_p) {
  PlaneResidual r;
  const Eigen::Vector3d d = p - plane.center;
  r.distance = plane.normal.dot(d);
  r.variance = plane_variance_at(plane, d) + plane.normal.dot(cov_p * plane.normal);
  return r;
}

}  // namespace hylivo::lio
