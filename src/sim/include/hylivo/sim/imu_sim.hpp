#pragma once
// IMU model: exact angular rate and specific force of the trajectory plus
// white noise (density / sqrt(dt) per sample) and bias random walks
// (density * sqrt(dt) per step). World gravity is -9.81 m/s^2 along z.
#include <cstdint>

#include <Eigen/Core>

#include <hylivo/common/types.hpp>
#include <hylivo/sim/rng.hpp>
#include <hylivo/sim/sim_config.hpp>
#include <hylivo/sim/trajectory.hpp>

namespace hylivo::sim {

constexpr double kGravity = 9.81;

/// Noise-free measurements of the body state.
inline ImuSample ideal_imu(const BodyState& s, TimeNs stamp) {
  ImuSample m;
  m.stamp = stamp;
  m.gyro = s.omega_body;
  m.accel = s.R_world_body.transpose() * (s.a_world + Eigen::Vector3d(0.0, 0.0, kGravity));
  return m;
}

class ImuSimulator {
 public:
  ImuSimulator(const ImuSimConfig& config, std::uint64_t seed)
      : config_(config), rng_(hash_key(seed, static_cast<std::uint64_t>(NoiseStream::kImu))),
        bg_(config.gyro_bias), ba_(config.accel_bias) {}

  /// Next sample (call at the configured rate, in time order).
  ImuSample sample(const BodyState& s, TimeNs stamp) {
    const double dt = 1.0 / config_.rate_hz;
    ImuSample m = ideal_imu(s, stamp);
    for (int i = 0; i < 3; ++i) {
      m.gyro[i] += bg_[i] + config_.gyro_noise / std::sqrt(dt) * rng_.gaussian();
      m.accel[i] += ba_[i] + config_.accel_noise / std::sqrt(dt) * rng_.gaussian();
    }
    for (int i = 0; i < 3; ++i) {
      bg_[i] += config_.gyro_bias_walk * std::sqrt(dt) * rng_.gaussian();
      ba_[i] += config_.accel_bias_walk * std::sqrt(dt) * rng_.gaussian();
    }
    return m;
  }
  [[nodiscard]] const Eigen::Vector3d& gyro_bias() const { return bg_; }
  [[nodiscard]] const Eigen::Vector3d& accel_bias() const { return ba_; }

 private:
  ImuSimConfig config_;
  Rng rng_;
  Eigen::Vector3d bg_, ba_;
};

}  // namespace hylivo::sim
