#pragma once
// A small synthetic world for the LIO tests and benchmark (independent of the
// simulator module): a box room with box obstacles, a smooth analytic IMU
// trajectory (static for the first seconds), exact or noisy IMU samples from
// it, and a spinning multi-beam LiDAR ray-cast against the boxes with a time
// per column.
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/types.hpp>
#include <hylivo/lio/manifold.hpp>

namespace hylivo::lio::testing {

struct Box {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

struct WorldOptions {
  Box room{{-8.0, -6.0, -1.5}, {9.0, 7.0, 3.5}};
  std::vector<Box> obstacles{{{2.0, 2.0, -1.5}, {3.0, 3.0, 3.5}}, {{-4.0, -3.5, -1.5}, {-2.5, -2.5, 0.5}},
                             {{4.0, -4.0, -1.5}, {6.0, -3.0, 1.0}}};
  double static_s = 1.0;        ///< at rest before moving
  double ramp_s = 1.0;          ///< smooth start of the motion
  double amplitude_m = 1.5;     ///< of the position oscillation
  double amplitude_rad = 0.35;  ///< of the attitude oscillation
  double speed = 1.0;           ///< frequency scale of the motion
  double imu_rate_hz = 200.0;
  double lidar_rate_hz = 10.0;
  int beams = 16;
  int columns = 512;
  double fov_up_deg = 15.0;
  double fov_down_deg = -15.0;
  double range_noise_m = 0.0;   ///< Gaussian range noise of the LiDAR
  double gyro_noise = 0.0;      ///< white-noise densities of the IMU
  double accel_noise = 0.0;
  std::uint32_t seed = 7;
  Se3 T_imu_lidar{Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.05, -0.02, 0.1)};
};

class SyntheticWorld {
 public:
  explicit SyntheticWorld(WorldOptions options);

  /// Ground-truth IMU pose in the world (z up, start at the origin, level).
  [[nodiscard]] Se3 pose(double t) const;
  [[nodiscard]] ImuSample imu(double t);
  /// One sweep starting at t_start (stamp), one column every 1/(rate·columns).
  [[nodiscard]] LidarScan scan(double t_start);
  /// Range along a unit ray from o to the first box face (inf if none).
  [[nodiscard]] double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const;
  [[nodiscard]] const WorldOptions& options() const { return options_; }

 private:
  [[nodiscard]] Eigen::Vector3d position(double t) const;
  [[nodiscard]] Eigen::Vector3d rotation_vector(double t) const;
  [[nodiscard]] double motion_weight(double t) const;
  WorldOptions options_;
  std::mt19937 rng_;
};

/// Messages of a whole sequence in receive order (an IMU sample at its stamp,
/// a scan at its end), as (time, kind) callbacks.
struct SequenceSink {
  virtual ~SequenceSink() = default;
  virtual void imu(const ImuSample& s) = 0;
  virtual void scan(const LidarScan& s) = 0;
};
void play(SyntheticWorld& world, double duration_s, SequenceSink& sink);

}  // namespace hylivo::lio::testing
