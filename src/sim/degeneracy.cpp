#include <Eigen/Eigenvalues>

#include <hylivo/common/so3.hpp>
#include <hylivo/sim/degeneracy.hpp>

namespace hylivo::sim {

LidarInformation lidar_information(const std::vector<ReturnTruth>& returns, const Eigen::Matrix3d& R_world_body,
                                   double sigma_m) {
  LidarInformation out;
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& r : returns) {
    const Eigen::Vector3d n = r.n_world.cast<double>();
    Eigen::Matrix<double, 1, 6> J;
    // d r / d(dtheta) for R Exp(dtheta): -n^T R [p_body]x ; d r / d t = n^T.
    J.head<3>() = -n.transpose() * R_world_body * so3::hat(r.p_body.cast<double>());
    J.tail<3>() = n.transpose();
    info.noalias() += J.transpose() * J;
  }
  out.info = info / (sigma_m * sigma_m);
  out.points = static_cast<int>(returns.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pos(out.info.bottomRightCorner<3, 3>());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> rot(out.info.topLeftCorner<3, 3>());
  out.position_eigenvalues = pos.eigenvalues();
  out.rotation_eigenvalues = rot.eigenvalues();
  out.weakest_direction = pos.eigenvectors().col(0);
  // Fixed sign for reproducible output: largest component positive.
  Eigen::Index k = 0;
  out.weakest_direction.cwiseAbs().maxCoeff(&k);
  if (out.weakest_direction[k] < 0) out.weakest_direction = -out.weakest_direction;
  return out;
}

}  // namespace hylivo::sim
