#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <hylivo/common/error.hpp>
#include <hylivo/sim/scenario.hpp>

namespace hylivo::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Matrix4d make_T(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = t;
  return T;
}

}  // namespace

std::vector<std::string> scenario_names() {
  return {"steady", "quad", "cave", "valley", "corridor", "hall", "tunnel"};
}

Eigen::Matrix4d default_T_imu_lidar(bool looking_down) {
  Eigen::Matrix3d R = euler_zyx(0.8 * kDeg, -0.6 * kDeg, 0.4 * kDeg);
  if (looking_down) R = R * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return make_T(R, {0.04, -0.02, 0.09});
}

Eigen::Matrix4d default_T_cam_lidar() {
  Eigen::Matrix3d R_cam_lidar;  // camera z = LiDAR x, camera x = -LiDAR y, camera y = -LiDAR z
  R_cam_lidar << 0, -1, 0, 0, 0, -1, 1, 0, 0;
  const Eigen::Matrix3d R = euler_zyx(0.5 * kDeg, 0.3 * kDeg, -0.4 * kDeg) * R_cam_lidar;
  const Eigen::Vector3d cam_in_lidar(0.06, 0.01, -0.08);
  return make_T(R, -R * cam_in_lidar);
}

SimConfig scenario_defaults(const std::string& name) {
  SimConfig c;
  if (name == "steady") {
    c = detail::steady_defaults();
  } else if (name == "quad") {
    c = detail::quad_defaults();
  } else if (name == "cave") {
    c = detail::cave_defaults();
  } else if (name == "valley") {
    c = detail::valley_defaults();
  } else if (name == "corridor") {
    c = detail::corridor_defaults();
  } else if (name == "hall") {
    c = detail::hall_defaults();
  } else if (name == "tunnel") {
    c = detail::tunnel_defaults();
  } else {
    fail(ErrorCode::kUsage, "sim: unknown scenario '{}' (choose one of: {})", name,
         fmt::join(scenario_names(), ", "));
  }
  c.scenario = name;
  return c;
}

Scenario build_scenario(const SimConfig& config) {
  if (config.motion.rest_s < 2.0) {
    fail(ErrorCode::kConfig, "sim: motion.rest_s = {} but the sequence must start with >= 2 s at rest",
         config.motion.rest_s);
  }
  if (config.duration_s <= 0.0) fail(ErrorCode::kConfig, "sim: duration_s must be > 0 (got {})", config.duration_s);
  for (const PointLight& l : config.illumination.lights) {
    if (!std::is_sorted(l.toggle_s.begin(), l.toggle_s.end())) {
      fail(ErrorCode::kConfig, "sim: illumination.lights[].toggle_s must be in increasing order");
    }
  }
  if (config.camera.gain_steps.size() % 2 != 0) {
    fail(ErrorCode::kConfig, "sim: camera.gain_steps must hold [time, gain] pairs (got {} values)",
         config.camera.gain_steps.size());
  }
  Scenario s;
  s.config = config;
  if (!(config.motion.ramp_s > 0.0)) fail(ErrorCode::kConfig, "sim: motion.ramp_s must be > 0 (got {})", config.motion.ramp_s);
  s.trajectory.rest_s = config.motion.rest_s;
  s.trajectory.ramp_s = config.motion.ramp_s;
  s.trajectory.speed = config.motion.speed_mps;
  if (config.scenario == "steady") {
    detail::build_steady(s);
  } else if (config.scenario == "quad") {
    detail::build_quad(s);
  } else if (config.scenario == "cave") {
    detail::build_cave(s);
  } else if (config.scenario == "valley") {
    detail::build_valley(s);
  } else if (config.scenario == "corridor") {
    detail::build_corridor(s);
  } else if (config.scenario == "hall") {
    detail::build_hall(s);
  } else if (config.scenario == "tunnel") {
    detail::build_tunnel(s);
  } else {
    fail(ErrorCode::kUsage, "sim: unknown scenario '{}' (choose one of: {})", config.scenario,
         fmt::join(scenario_names(), ", "));
  }
  return s;
}

}  // namespace hylivo::sim
