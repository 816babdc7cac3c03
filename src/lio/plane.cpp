#include <hylivo/lio/plane.hpp>

#include <cmath>

#include <Eigen/Eigenvalues>

namespace hylivo::lio {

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
  plane.cov.setZero();
  Eigen::Matrix<double, 6, 3> J;
  Eigen::Matrix3d F;
  for (const PointWithCov& pc : points) {
    F.row(0).setZero();
    for (int m = 1; m < 3; ++m) {
      const double gap = lambda(0) - lambda(m);
      if (std::abs(gap) < 1e-12) {
        F.row(m).setZero();
        continue;
      }
      F.row(m) = (pc.p - plane.center).transpose() *
                 (U.col(m) * U.col(0).transpose() + U.col(0) * U.col(m).transpose()) / (n * gap);
    }
    J.topRows<3>() = U * F;
    J.bottomRows<3>() = Eigen::Matrix3d::Identity() / n;
    plane.cov += J * pc.cov * J.transpose();
  }
  return plane;
}

PlaneResidual plane_residual(const Plane& plane, const Eigen::Vector3d& p, const Eigen::Matrix3d& cov_p) {
  PlaneResidual r;
  const Eigen::Vector3d d = p - plane.center;
  r.distance = plane.normal.dot(d);
  Eigen::Matrix<double, 1, 6> J;
  J.head<3>() = d.transpose();
  J.tail<3>() = -plane.normal.transpose();
  r.variance = (J * plane.cov * J.transpose())(0, 0) + plane.normal.dot(cov_p * plane.normal);
  return r;
}

}  // namespace hylivo::lio
