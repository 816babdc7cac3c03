#pragma once
// How well one LiDAR scan constrains the pose by point-to-plane registration,
// from the ground truth: information J^T J / sigma^2 of the residuals
// r_i = n_i . (R p_i + t - q_i) with respect to a right rotation perturbation
// and the position (world frame). Small eigenvalues = directions the LiDAR
// cannot observe (e.g. along a smooth tunnel, horizontally over flat ground).
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <hylivo/sim/lidar_sim.hpp>

namespace hylivo::sim {

struct LidarInformation {
  Eigen::Matrix<double, 6, 6> info = Eigen::Matrix<double, 6, 6>::Zero();  ///< [rotation, position]
  int points = 0;
  Eigen::Vector3d position_eigenvalues = Eigen::Vector3d::Zero();  ///< ascending (1/m^2)
  Eigen::Vector3d rotation_eigenvalues = Eigen::Vector3d::Zero();  ///< ascending (1/rad^2)
  Eigen::Vector3d weakest_direction = Eigen::Vector3d::UnitX();    ///< world frame, position
  [[nodiscard]] double position_ratio() const {
    return position_eigenvalues[2] > 0 ? position_eigenvalues[0] / position_eigenvalues[2] : 0.0;
  }
};

/// Information of the returns of one scan; R_world_body is the body attitude
/// (the scan's reference), sigma the point-to-plane noise.
LidarInformation lidar_information(const std::vector<ReturnTruth>& returns, const Eigen::Matrix3d& R_world_body,
                                   double sigma_m);

}  // namespace hylivo::sim
