#pragma once
// A C2-continuous ground-truth trajectory with analytic derivatives, so the
// simulated IMU measures the exact angular rate and specific force.
//
//   s(t)  = speed * integral of w(t)        (path length; w = quintic smooth step
//                                             from 0 at the end of the rest phase to 1)
//   p(t)  = P(s(t)) + w(t) * shake(t)       P: Fourier curve in s (+ linear term)
//   yaw   = heading of P'(s) (optional) + yaw0 + w(t) * shake_yaw(t) + pulses(t)
//   pitch, roll likewise (no heading term);  R = Rz(yaw) Ry(pitch) Rx(roll)
//
// Pulses are smooth steps A * Phi((t - c) / sigma) (Phi: normal CDF): abrupt but
// C-infinity rotations (handheld "whip" motions).
#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace hylivo::sim {

/// One Fourier term: amp * sin(freq * x + phase); x is s (metres) or t (seconds).
struct Wave {
  double amp = 0.0;
  double freq = 0.0;  ///< rad per metre or rad per second
  double phase = 0.0;
};

/// A smooth step of an Euler angle: amp * Phi((t - center_s) / sigma_s).
struct Pulse {
  int axis = 0;  ///< 0 yaw, 1 pitch, 2 roll
  double amp = 0.0;
  double center_s = 0.0;
  double sigma_s = 0.1;
};

struct TrajectorySpec {
  double rest_s = 2.0;   ///< at rest before moving
  double ramp_s = 2.0;   ///< speed-up time (quintic)
  double speed = 1.0;    ///< path speed after the ramp (m/s along s)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d linear = Eigen::Vector3d::UnitX();  ///< P(s) linear coefficient (unit-ish)
  std::array<std::vector<Wave>, 3> path;              ///< per axis, in s
  std::array<std::vector<Wave>, 3> shake_pos;         ///< per axis, in t (times w)
  bool follow_heading = true;
  Eigen::Vector3d angles0 = Eigen::Vector3d::Zero();  ///< yaw, pitch, roll offsets (rad)
  std::array<std::vector<Wave>, 3> shake_angles;      ///< yaw, pitch, roll in t (times w)
  std::vector<Pulse> pulses;
};

/// The state of the body (IMU) frame at one time.
struct BodyState {
  Eigen::Matrix3d R_world_body = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();       ///< kinematic acceleration
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();    ///< angular rate in the body frame

  [[nodiscard]] Eigen::Isometry3d pose() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R_world_body;
    T.translation() = p_world;
    return T;
  }
};

class Trajectory {
 public:
  explicit Trajectory(TrajectorySpec spec);
  /// State at time t (seconds since the sequence start).
  [[nodiscard]] BodyState state(double t) const;
  [[nodiscard]] Eigen::Isometry3d pose(double t) const { return state(t).pose(); }
  [[nodiscard]] const TrajectorySpec& spec() const { return spec_; }
  /// Path length s(t) (m).
  [[nodiscard]] double path_length(double t) const;

 private:
  TrajectorySpec spec_;
};

/// Z-Y-X Euler angles (yaw, pitch, roll) to a rotation matrix.
Eigen::Matrix3d euler_zyx(double yaw, double pitch, double roll);

}  // namespace hylivo::sim
