#include <cmath>

#include <hylivo/sim/rng.hpp>
#include <hylivo/sim/world.hpp>

namespace hylivo::sim {

World::World(const SimConfig& config)
    : scenario_(build_scenario(config)), trajectory_(scenario_.trajectory),
      texture_(hash_key(config.seed, static_cast<std::uint64_t>(NoiseStream::kTexture))) {
  caster_ = std::make_unique<RayCaster>(scenario_.mesh);
  const SimConfig& c = scenario_.config;  // as the scenario completed it
  illumination_ = std::make_unique<Illumination>(c.illumination, c.seed, caster_.get());
  T_imu_lidar_.matrix() = c.lidar.T_imu_lidar;
  Eigen::Isometry3d T_cam_lidar;
  T_cam_lidar.matrix() = c.camera.T_cam_lidar;
  T_imu_cam_ = T_imu_lidar_ * T_cam_lidar.inverse();
  lidar_ = std::make_unique<LidarSimulator>(c.lidar, *caster_, c.seed);
  if (c.camera.enabled) {
    camera_ = std::make_unique<CameraSimulator>(c.camera, *caster_, texture_, *illumination_, c.seed, T_imu_cam_);
  }
  const BodyState s0 = trajectory_.state(0.0);
  const Eigen::Vector3d x = s0.R_world_body.col(0);
  Eigen::Isometry3d T_scene_world = Eigen::Isometry3d::Identity();
  T_scene_world.linear() = Eigen::AngleAxisd(std::atan2(x.y(), x.x()), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_scene_world.translation() = s0.p_world;
  T_world_scene_ = T_scene_world.inverse();
}

}  // namespace hylivo::sim
