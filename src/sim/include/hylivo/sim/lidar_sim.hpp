#pragma once
// LiDAR models: an Ouster-like spinning sensor (beams x columns, each column
// cast from the pose at its own firing time, so scans carry real motion
// distortion) and a Livox-Avia-like non-repetitive rosette (each point at its
// own time). Returns weaker than the detection limit are lost: the reach for a
// surface is max_range * sqrt(reflectivity * cos(incidence)); plus random
// dropouts and Gaussian range noise.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include <hylivo/common/types.hpp>
#include <hylivo/sim/raycaster.hpp>
#include <hylivo/sim/sim_config.hpp>

namespace hylivo::sim {

/// Ground truth of one return, for the degeneracy analysis and tests.
struct ReturnTruth {
  Eigen::Vector3f p_world;   ///< the true surface point
  Eigen::Vector3f n_world;   ///< surface normal
  Eigen::Vector3f p_body;    ///< the true point in the body frame at its firing time
};

struct SimulatedScan {
  LidarScan scan;                  ///< stamp = scan start; points in the LiDAR frame
  std::vector<ReturnTruth> truth;  ///< one per point of `scan`
};

using PoseAt = std::function<Eigen::Isometry3d(double)>;  ///< T_world_imu at time t (s)

/// Offset of a scan's last firing from its start (s), before the blocked rear
/// sector (`blocked_deg`): the stamp of its last return when none is lost.
[[nodiscard]] double last_firing_offset_s(const LidarSimConfig& config);

class LidarSimulator {
 public:
  LidarSimulator(const LidarSimConfig& config, const RayCaster& caster, std::uint64_t seed);

  /// Scan `index`, starting at t_start (s, sequence time); `stamp` is its ROS time.
  [[nodiscard]] SimulatedScan scan(int index, double t_start, TimeNs stamp, const PoseAt& T_world_imu) const;
  [[nodiscard]] const LidarSimConfig& config() const { return config_; }

 private:
  /// Directions (LiDAR frame) and firing offsets (s) of one scan.
  void pattern(double t_start, std::vector<Eigen::Vector3f>& dirs, std::vector<double>& offsets,
               std::vector<std::uint16_t>& rings) const;
  LidarSimConfig config_;
  const RayCaster& caster_;
  std::uint64_t seed_;
  Eigen::Isometry3d T_imu_lidar_;
};

}  // namespace hylivo::sim
