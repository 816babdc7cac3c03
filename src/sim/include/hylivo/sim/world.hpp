#pragma once
// One simulated world ready to sense: the scenario (mesh, trajectory, config),
// its Embree scene, texture and illumination, and the sensor models. Used by
// simulate() and directly by tests that need ground truth in process.
#include <memory>

#include <Eigen/Geometry>

#include <hylivo/sim/camera_sim.hpp>
#include <hylivo/sim/illumination.hpp>
#include <hylivo/sim/lidar_sim.hpp>
#include <hylivo/sim/raycaster.hpp>
#include <hylivo/sim/scenario.hpp>
#include <hylivo/sim/texture.hpp>
#include <hylivo/sim/trajectory.hpp>

namespace hylivo::sim {

class World {
 public:
  explicit World(const SimConfig& config);

  [[nodiscard]] const Scenario& scenario() const { return scenario_; }
  [[nodiscard]] const SimConfig& config() const { return scenario_.config; }
  [[nodiscard]] const Trajectory& trajectory() const { return trajectory_; }
  [[nodiscard]] const RayCaster& caster() const { return *caster_; }
  [[nodiscard]] const Texture& texture() const { return texture_; }
  [[nodiscard]] const Illumination& illumination() const { return *illumination_; }
  [[nodiscard]] const LidarSimulator& lidar() const { return *lidar_; }
  [[nodiscard]] bool has_camera() const { return camera_ != nullptr; }
  [[nodiscard]] CameraSimulator& camera() { return *camera_; }  ///< only when has_camera()
  [[nodiscard]] const Eigen::Isometry3d& T_imu_lidar() const { return T_imu_lidar_; }
  [[nodiscard]] const Eigen::Isometry3d& T_imu_cam() const { return T_imu_cam_; }
  /// Scene frame -> output world frame (origin at the start position, start yaw, z up).
  [[nodiscard]] const Eigen::Isometry3d& T_world_scene() const { return T_world_scene_; }
  /// Body pose in the output world frame at sequence time t.
  [[nodiscard]] Eigen::Isometry3d T_world_imu(double t) const { return T_world_scene_ * trajectory_.pose(t); }

 private:
  Scenario scenario_;
  Trajectory trajectory_;
  std::unique_ptr<RayCaster> caster_;
  Texture texture_;
  std::unique_ptr<Illumination> illumination_;
  std::unique_ptr<LidarSimulator> lidar_;
  std::unique_ptr<CameraSimulator> camera_;
  Eigen::Isometry3d T_imu_lidar_, T_imu_cam_, T_world_scene_;
};

}  // namespace hylivo::sim
