#pragma once
// The simulator's entry point: one call writes a complete sequence folder
//   sequence.bag      IMU (sensor_msgs/Imu), LiDAR (PointCloud2 or livox CustomMsg),
//                     camera (Image or CompressedImage)
//   groundtruth.tum   IMU pose in the world frame at IMU rate
//   config.yaml       a complete `hylivo run` config (topics, calibration, noise, tuning hints)
//   degeneracy.csv    per LiDAR scan: eigenvalues of the point-to-plane information
//   exposure.csv      per image: exposure time, gain, mean signal, saturation, sub-exposures
//   sim.yaml          the effective simulator config
// Same options -> byte-identical files.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <hylivo/common/types.hpp>
#include <hylivo/pipeline/config.hpp>
#include <hylivo/sim/scenario.hpp>
#include <hylivo/sim/sim_config.hpp>

namespace hylivo::sim {

/// ROS time of sequence time 0 (1000 s: positive, and exact in TUM seconds).
constexpr TimeNs kSequenceEpochNs = 1000 * kNsPerSec;
inline TimeNs to_stamp(double t) { return kSequenceEpochNs + from_seconds(t); }

struct ScenarioOptions {
  std::string scenario = "steady";
  std::uint64_t seed = 1;
  double duration_s = 0.0;             ///< 0: the scenario's default (60 s)
  std::vector<std::string> overrides;  ///< `key.sub=value` on the simulator config (sim.yaml keys)
};

struct SimulationSummary {
  std::filesystem::path out_dir;
  std::size_t imu_messages = 0, lidar_messages = 0, image_messages = 0;
  std::size_t lidar_points = 0;
  std::uint64_t rays = 0;
  double wall_s = 0.0;
  double camera_s = 0.0, lidar_s = 0.0;  ///< wall time spent rendering / scanning
  double min_position_ratio = 1.0;       ///< smallest eigenvalue ratio of the LiDAR position information
  static constexpr double kBlurredPx = 4.0;
  std::size_t blurred_images = 0;        ///< images whose blur streak (RenderedImage::blur_px) exceeds kBlurredPx
  double max_blur_px = 0.0;
};

/// Scenario defaults + duration + seed + overrides (throws kUsage / kConfig).
SimConfig resolve_config(const ScenarioOptions& options);
/// The `hylivo run` config of a simulated sequence.
pipeline::Config run_config(const Scenario& scenario);
/// Writes the sequence folder (created if needed; throws kIo, kConfig).
SimulationSummary simulate(const ScenarioOptions& options, const std::filesystem::path& out_dir);
SimulationSummary simulate(const SimConfig& config, const std::filesystem::path& out_dir);

}  // namespace hylivo::sim
