#pragma once
// The filter state of hylivo (FAST-LIVO2's 19-dimensional error state).
// Nominal state x, error state dx with the right perturbation R * Exp(dθ):
//   index 0-2 rotation θ, 3-5 position p, 6 inverse exposure τ,
//   7-9 velocity v, 10-12 gyro bias bg, 13-15 accel bias ba, 16-18 gravity g.
#include <Eigen/Core>

#include <hylivo/common/types.hpp>

namespace hylivo::lio {

constexpr int kStateDim = 19;
constexpr int kRot = 0;
constexpr int kPos = 3;
constexpr int kExp = 6;
constexpr int kVel = 7;
constexpr int kBg = 10;
constexpr int kBa = 13;
constexpr int kGrav = 16;

using StateVector = Eigen::Matrix<double, kStateDim, 1>;
using StateMatrix = Eigen::Matrix<double, kStateDim, kStateDim>;

struct State {
  TimeNs stamp = 0;
  Eigen::Matrix3d R_world_imu = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_world_imu = Eigen::Vector3d::Zero();
  double inv_exposure = 1.0;  ///< τ: photometric scale of the current image (1 / exposure time, normalised)
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  Eigen::Vector3d g_world = Eigen::Vector3d(0.0, 0.0, -9.81);
  StateMatrix P = StateMatrix::Identity() * 1e-4;  ///< error-state covariance
};

}  // namespace hylivo::lio
