// hall (handheld loop in a small hall) and tunnel (straight, smooth, weak along
// the axis): the LiDAR-inertial test cases of issue 20, with the sensor set-up of
// a handheld Ouster-like rig: IMU biases of up to 0.07 m/s² and 0.005 rad/s
// (constant + random walk), the 50° behind the sensor blocked by the carrier,
// sweep-start stamps with per-point t in ns, 2 s at rest before the motion.
#include <cmath>

#include <hylivo/sim/rng.hpp>
#include <hylivo/sim/scenario.hpp>

namespace hylivo::sim::detail {
namespace {

using V3 = Eigen::Vector3f;

/// The handheld rig: biases at the top of a MEMS IMU's range, the carrier behind the LiDAR.
SimConfig handheld_rig() {
  SimConfig c;
  c.lidar.T_imu_lidar = default_T_imu_lidar(false);
  c.lidar.blocked_deg = 50.0;
  c.camera.T_cam_lidar = default_T_cam_lidar();
  c.imu.gyro_bias = Eigen::Vector3d(0.005, -0.004, 0.003);
  c.imu.accel_bias = Eigen::Vector3d(0.07, -0.05, 0.06);
  c.motion.rest_s = 2.0;
  return c;
}

}  // namespace

SimConfig hall_defaults() {
  SimConfig c = handheld_rig();
  c.duration_s = 40.0;
  c.motion.speed_mps = 1.0;
  c.camera.auto_exposure = false;
  c.camera.exposure_s = 0.006;
  c.illumination.ambient = 0.8;
  c.illumination.sky = 0.5;
  for (int i = 0; i < 4; ++i) {
    PointLight l;
    l.position = {-6.0 + 4.0 * i, (i % 2 == 0) ? 2.0 : -2.0, 4.6};
    l.intensity = 12.0;
    c.illumination.lights.push_back(l);
  }
  return c;
}

void build_hall(Scenario& s) {
  Mesh& m = s.mesh;
  Rng rng(hash_key(s.config.seed, static_cast<std::uint64_t>(NoiseStream::kWorld)));
  const auto wall = m.add_material(material(0.55F, 0.55F, 2.0F, 0.35F, 0.6F, {1.0F, 0.95F, 0.9F}));
  const auto floor = m.add_material(material(0.35F, 0.6F, 1.4F, 0.4F, 0.4F, {0.9F, 0.95F, 1.0F}));
  const auto ceiling = m.add_material(material(0.6F, 0.4F, 2.5F, 0.2F, 0.6F));
  const auto pillar = m.add_material(material(0.45F, 0.5F, 0.8F, 0.3F, 0.5F, {1.0F, 0.9F, 0.8F}));
  const auto shelf = m.add_material(material(0.4F, 0.6F, 0.5F, 0.3F, 0.5F, {0.8F, 0.9F, 1.1F}));
  const std::vector<std::uint16_t> crates = crate_materials(m, rng);
  const float X = 10.F, Y = 6.F, H = 5.F;
  add_room(m, X, Y, H, floor, ceiling, wall);
  for (int i = 0; i < 3; ++i) {  // two rows of pillars
    for (float y : {-3.8F, 3.8F}) {
      const float x = -5.F + 5.F * static_cast<float>(i);
      m.add_box({x - 0.3F, y - 0.3F, 0.F}, {x + 0.3F, y + 0.3F, H}, pillar);
    }
  }
  for (int k = 0; k < 4; ++k) {  // shelves along the long walls: uprights and boards
    const float x0 = -8.F + 4.5F * static_cast<float>(k);
    const float y = (k % 2 == 0) ? -Y + 0.35F : Y - 0.35F;
    for (float x : {x0, x0 + 2.4F}) m.add_box({x - 0.04F, y - 0.3F, 0.F}, {x + 0.04F, y + 0.3F, 2.2F}, shelf);
    for (float z : {0.15F, 0.9F, 1.6F, 2.2F}) m.add_box({x0, y - 0.3F, z - 0.03F}, {x0 + 2.4F, y + 0.3F, z}, shelf);
  }
  for (int k = 0; k < 5; ++k) {  // a row of crates in the middle of the loop
    const float x = -3.F + 1.5F * static_cast<float>(k);
    const auto h = static_cast<float>(rng.uniform(0.5, 1.8));
    const auto w = static_cast<float>(rng.uniform(0.5, 1.0));
    m.add_box({x - 0.5F * w, -0.6F, 0.F}, {x + 0.5F * w, static_cast<float>(rng.uniform(-0.1, 0.7)), h},
              crates[static_cast<std::size_t>(k) % crates.size()]);
  }
  for (int k = 0; k < 10; ++k) {  // crates along the short walls and in the corners
    const int side = k % 2;
    const auto u = static_cast<float>(rng.uniform(-0.85, 0.85));
    const auto w = static_cast<float>(rng.uniform(0.5, 1.4));
    const auto d = static_cast<float>(rng.uniform(0.5, 1.0));
    const auto h = static_cast<float>(rng.uniform(0.4, 2.0));
    const V3 c((side == 0 ? -1.F : 1.F) * (X - 0.5F * d - 0.1F), u * (Y - 1.F), 0.F);
    m.add_box(c - V3(0.5F * d, 0.5F * w, 0.F), c + V3(0.5F * d, 0.5F * w, h),
              crates[static_cast<std::size_t>(k) % crates.size()]);
  }
  // Handheld loop around the crates: an ellipse of semi-axes 6 x 2.4 m, walking gait.
  auto& t = s.trajectory;
  const double a = 6.0, b = 2.4, rho = 0.5 * (a + b);
  t.origin = {0.0, -b, 1.4};
  t.linear = Eigen::Vector3d::Zero();
  t.path[0] = {{a, 1.0 / rho, 0.0}};
  t.path[1] = {{-b, 1.0 / rho, M_PI / 2}};
  t.follow_heading = true;
  const double sh = s.config.motion.shake;
  t.shake_pos[2] = {{0.02 * sh, 2 * M_PI * 1.7, 0.0}};
  t.shake_pos[1] = {{0.012 * sh, 2 * M_PI * 0.85, 0.4}};
  t.shake_angles[0] = {{0.12 * sh, 2 * M_PI * 0.15, 0.0}, {0.012 * sh, 2 * M_PI * 0.85, 1.0}};
  t.shake_angles[1] = {{0.06 * sh, 2 * M_PI * 0.23, 0.5}, {0.01 * sh, 2 * M_PI * 1.7, 0.2}};
  t.shake_angles[2] = {{0.03 * sh, 2 * M_PI * 0.31, 1.1}, {0.012 * sh, 2 * M_PI * 0.85, 2.0}};
  s.hints.voxel_size_m = 0.5;
  s.description = "hall 20x12x5 m, pillars, crates, shelves; handheld loop 1 m/s; biased IMU, rear 50 deg blocked";
}

SimConfig tunnel_defaults() {
  SimConfig c = handheld_rig();
  c.duration_s = 40.0;
  c.motion.speed_mps = 1.25;
  c.camera.exposure_s = 0.012;
  c.camera.gain = 2.0;
  auto& l = c.illumination;
  l.ambient = 0.25;
  l.sky = 0.0;
  l.headlamp = 3.0;
  for (int i = 0; i < 14; ++i) {
    PointLight p;
    p.position = {-36.0 + 6.0 * i, 0.0, 3.3};
    p.intensity = 6.0;
    l.lights.push_back(p);
  }
  return c;
}

void build_tunnel(Scenario& s) {
  Mesh& m = s.mesh;
  Rng rng(hash_key(s.config.seed, static_cast<std::uint64_t>(NoiseStream::kWorld)));
  const auto wall = m.add_material(material(0.5F, 0.5F, 3.F, 0.35F, 0.35F, {1.0F, 0.97F, 0.92F}));
  const auto floor = m.add_material(material(0.3F, 0.6F, 1.5F, 0.4F, 0.3F));
  const auto cabinet = m.add_material(material(0.6F, 0.4F, 0.4F, 0.2F, 0.7F, {0.9F, 0.95F, 1.1F}));
  // A straight rectangular tube, 80 m long, open at both ends (nothing beyond the
  // portals): every wall normal is orthogonal to the axis x.
  const float x0 = -40.F, x1 = 40.F, Y = 2.F, H = 3.5F;
  m.add_quad({x0, -Y, 0}, {x1, -Y, 0}, {x1, Y, 0}, {x0, Y, 0}, floor);
  m.add_quad({x0, -Y, H}, {x0, Y, H}, {x1, Y, H}, {x1, -Y, H}, wall);
  m.add_quad({x0, -Y, 0}, {x0, -Y, H}, {x1, -Y, H}, {x1, -Y, 0}, wall);
  m.add_quad({x0, Y, 0}, {x1, Y, 0}, {x1, Y, H}, {x0, Y, H}, wall);
  // Three small cabinets against the walls: the only structure along the axis.
  const float cx[3] = {-24.F, -2.F, 18.F};
  for (int k = 0; k < 3; ++k) {
    const float x = cx[k] + static_cast<float>(rng.uniform(-2.0, 2.0));
    const float y = (k % 2 == 0) ? -Y : Y - 0.4F;
    m.add_box({x - 0.3F, y, 0.F}, {x + 0.3F, y + 0.4F, 1.2F}, cabinet);
  }
  auto& t = s.trajectory;
  t.origin = {-32.0, 0.2, 1.3};
  t.linear = Eigen::Vector3d::UnitX();
  t.path[1] = {{0.3, 1.0 / 6.0, 0.0}};
  t.path[2] = {{0.04, 1.0 / 4.0, 0.0}};
  t.follow_heading = true;
  const double sh = s.config.motion.shake;
  t.shake_pos[2] = {{0.02 * sh, 2 * M_PI * 1.8, 0.0}};
  t.shake_pos[1] = {{0.012 * sh, 2 * M_PI * 0.9, 0.4}};
  t.shake_angles[0] = {{0.1 * sh, 2 * M_PI * 0.12, 0.0}, {0.01 * sh, 2 * M_PI * 0.9, 1.0}};
  t.shake_angles[1] = {{0.05 * sh, 2 * M_PI * 0.19, 0.5}, {0.008 * sh, 2 * M_PI * 1.8, 0.2}};
  t.shake_angles[2] = {{0.02 * sh, 2 * M_PI * 0.29, 2.0}};
  s.hints.voxel_size_m = 0.5;
  s.description = "straight tunnel 80x4x3.5 m, smooth walls, 3 small cabinets (weak along the axis), open ends; "
                  "walking 1.25 m/s; biased IMU, rear 50 deg blocked";
}

}  // namespace hylivo::sim::detail
