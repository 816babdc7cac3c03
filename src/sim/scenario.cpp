#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <hylivo/common/error.hpp>
#include <hylivo/sim/rng.hpp>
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

namespace detail {

void add_aggressive_bursts(Scenario& s) {
  const MotionConfig& m = s.config.motion;
  if (!(m.peak_rate_rad_s > 0.0) || !(m.burst_s > 0.2) || !(m.calm_s >= 0.0)) {
    fail(ErrorCode::kConfig, "sim: motion.aggressive needs motion.peak_rate_rad_s > 0, motion.burst_s > 0.2 and "
                             "motion.calm_s >= 0 (got {}, {}, {})",
         m.peak_rate_rad_s, m.burst_s, m.calm_s);
  }
  // Each jerk is a pair of smooth steps on one Euler angle (there and back, 0.1-0.3 s apart), so the
  // attitude returns; jerks follow each other every 0.1-0.2 s inside a burst (2.5-5 Hz of shaking).
  Rng rng(hash_key(s.config.seed, static_cast<std::uint64_t>(NoiseStream::kMotion)));
  std::vector<Pulse> bursts;
  const double t_end = s.config.duration_s - 0.5;
  double t = m.rest_s + m.ramp_s + rng.uniform(0.3, 1.0) * m.calm_s;
  while (t < t_end) {
    const double burst_end = std::min(t + m.burst_s * rng.uniform(0.6, 1.4), t_end);
    for (; t < burst_end; t += rng.uniform(0.1, 0.2)) {
      const double u = rng.uniform();
      const int axis = u < 0.45 ? 0 : (u < 0.8 ? 1 : 2);  // yaw, pitch, roll
      const double amp = (rng.uniform() < 0.5 ? -1.0 : 1.0) * rng.uniform(0.4, 1.0);
      const double sigma = rng.uniform(0.035, 0.06);
      bursts.push_back({axis, amp, t, sigma});
      bursts.push_back({axis, -amp, t + rng.uniform(0.1, 0.3), sigma});
    }
    t = burst_end + m.calm_s * rng.uniform(0.6, 1.4);
  }
  // Scale the amplitudes so that the bursts' own angular rate peaks at aggressive x peak_rate_rad_s.
  double peak = 0.0;
  for (double tt = m.rest_s; tt < s.config.duration_s; tt += 0.002) {
    Eigen::Vector3d rate = Eigen::Vector3d::Zero();
    for (const Pulse& p : bursts) {
      const double z = (tt - p.center_s) / p.sigma_s;
      if (std::abs(z) < 6.0) rate[p.axis] += p.amp * std::exp(-0.5 * z * z) / (std::sqrt(2.0 * M_PI) * p.sigma_s);
    }
    peak = std::max(peak, rate.norm());
  }
  const double scale = peak > 0.0 ? m.aggressive * m.peak_rate_rad_s / peak : 0.0;
  for (Pulse& p : bursts) {
    p.amp *= scale;
    s.trajectory.pulses.push_back(p);
  }
}

}  // namespace detail

std::vector<std::string> scenario_names() {
  return {"steady", "quad", "cave", "valley", "corridor", "corridor_shake", "hall", "tunnel"};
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
  } else if (name == "corridor_shake") {
    c = detail::corridor_shake_defaults();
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
  if (!(config.motion.aggressive >= 0.0)) {
    fail(ErrorCode::kConfig, "sim: motion.aggressive must be >= 0 (0: no bursts; got {})", config.motion.aggressive);
  }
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
  } else if (config.scenario == "corridor" || config.scenario == "corridor_shake") {
    detail::build_corridor(s);
  } else if (config.scenario == "hall") {
    detail::build_hall(s);
  } else if (config.scenario == "tunnel") {
    detail::build_tunnel(s);
  } else {
    fail(ErrorCode::kUsage, "sim: unknown scenario '{}' (choose one of: {})", config.scenario,
         fmt::join(scenario_names(), ", "));
  }
  if (config.motion.aggressive > 0.0) detail::add_aggressive_bursts(s);
  return s;
}

}  // namespace hylivo::sim
