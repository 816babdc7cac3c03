// steady (indoor hall) and quad (courtyard) scenarios.
#include <cmath>

#include <hylivo/sim/rng.hpp>
#include <hylivo/sim/scenario.hpp>

namespace hylivo::sim::detail {
namespace {

using V3 = Eigen::Vector3f;

/// A closed elliptic loop of semi-axes (a, b) starting at (0, -b) heading +x.
void ellipse_path(TrajectorySpec& t, double a, double b, double z) {
  const double rho = 0.5 * (a + b);
  t.origin = {0.0, -b, z};
  t.linear = Eigen::Vector3d::Zero();
  t.path[0] = {{a, 1.0 / rho, 0.0}};
  t.path[1] = {{-b, 1.0 / rho, M_PI / 2}};
  t.follow_heading = true;
}

/// Walking gait: vertical bob at the step rate, lateral sway at half of it, head motion.
void walking(TrajectorySpec& t, double severity) {
  t.shake_pos[2] = {{0.025 * severity, 2 * M_PI * 1.8, 0.0}};
  t.shake_pos[1] = {{0.015 * severity, 2 * M_PI * 0.9, 0.4}};
  t.shake_angles[0] = {{0.15 * severity, 2 * M_PI * 0.13, 0.0}, {0.01 * severity, 2 * M_PI * 0.9, 1.0}};
  t.shake_angles[1] = {{0.05 * severity, 2 * M_PI * 0.21, 0.5}, {0.008 * severity, 2 * M_PI * 1.8, 0.2}};
  t.shake_angles[2] = {{0.012 * severity, 2 * M_PI * 0.9, 2.0}};
}

}  // namespace

Material material(float grey, float contrast, float scale, float stains, float refl, const Eigen::Vector3f& tint) {
  Material m;
  m.albedo = grey * tint;
  m.contrast = contrast;
  m.scale_m = scale;
  m.stains = stains;
  m.reflectivity = refl;
  return m;
}

void add_room(Mesh& m, float X, float Y, float H, std::uint16_t floor, std::uint16_t ceiling, std::uint16_t wall) {
  m.add_quad({-X, -Y, 0}, {X, -Y, 0}, {X, Y, 0}, {-X, Y, 0}, floor);
  m.add_quad({-X, -Y, H}, {-X, Y, H}, {X, Y, H}, {X, -Y, H}, ceiling);
  m.add_quad({-X, -Y, 0}, {-X, -Y, H}, {X, -Y, H}, {X, -Y, 0}, wall);
  m.add_quad({-X, Y, 0}, {X, Y, 0}, {X, Y, H}, {-X, Y, H}, wall);
  m.add_quad({-X, -Y, 0}, {-X, Y, 0}, {-X, Y, H}, {-X, -Y, H}, wall);
  m.add_quad({X, -Y, 0}, {X, -Y, H}, {X, Y, H}, {X, Y, 0}, wall);
}

std::vector<std::uint16_t> crate_materials(Mesh& m, Rng& rng) {
  std::vector<std::uint16_t> crates;
  for (int k = 0; k < 4; ++k) {
    crates.push_back(m.add_material(material(static_cast<float>(rng.uniform(0.3, 0.7)), 0.6F,
                                             static_cast<float>(rng.uniform(0.3, 0.9)), 0.3F, 0.5F,
                                             V3(static_cast<float>(rng.uniform(0.7, 1.2)), 1.F,
                                                static_cast<float>(rng.uniform(0.6, 1.1))))));
  }
  return crates;
}

SimConfig steady_defaults() {
  SimConfig c;
  c.motion.speed_mps = 1.2;
  c.lidar.T_imu_lidar = default_T_imu_lidar(false);
  c.camera.T_cam_lidar = default_T_cam_lidar();
  c.camera.auto_exposure = false;
  c.camera.exposure_s = 0.006;
  c.illumination.ambient = 0.8;
  c.illumination.sky = 0.5;
  for (int i = 0; i < 6; ++i) {
    PointLight l;
    l.position = {-12.5 + 5.0 * i, (i % 2 == 0) ? 3.0 : -3.0, 7.0};
    l.intensity = 18.0;
    c.illumination.lights.push_back(l);
  }
  return c;
}

void build_steady(Scenario& s) {
  Mesh& m = s.mesh;
  Rng rng(hash_key(s.config.seed, static_cast<std::uint64_t>(NoiseStream::kWorld)));
  const auto wall = m.add_material(material(0.55F, 0.55F, 2.5F, 0.35F, 0.6F, {1.0F, 0.97F, 0.9F}));
  const auto floor = m.add_material(material(0.35F, 0.6F, 1.6F, 0.4F, 0.4F, {0.9F, 0.95F, 1.0F}));
  const auto ceiling = m.add_material(material(0.6F, 0.4F, 3.0F, 0.2F, 0.6F));
  const auto pillar = m.add_material(material(0.45F, 0.5F, 0.8F, 0.3F, 0.5F, {1.0F, 0.9F, 0.8F}));
  const std::vector<std::uint16_t> crates = crate_materials(m, rng);
  const float X = 18.F, Y = 12.F, H = 8.F;
  add_room(m, X, Y, H, floor, ceiling, wall);
  for (int i = 0; i < 5; ++i) {  // two rows of pillars
    for (float y : {-7.5F, 7.5F}) {
      const float x = -12.F + 6.F * static_cast<float>(i);
      m.add_box({x - 0.4F, y - 0.4F, 0.F}, {x + 0.4F, y + 0.4F, H}, pillar);
    }
  }
  for (int i = 0; i < 9; ++i) {  // ceiling beams across
    const float x = -16.F + 4.F * static_cast<float>(i);
    m.add_box({x - 0.2F, -Y, H - 0.6F}, {x + 0.2F, Y, H}, pillar);
  }
  for (int k = 0; k < 7; ++k) {  // central island inside the loop
    const float x = -4.F + 1.3F * static_cast<float>(k);
    const auto h = static_cast<float>(rng.uniform(0.6, 2.6));
    const auto w = static_cast<float>(rng.uniform(0.5, 1.1));
    m.add_box({x - 0.5F * w, -1.1F, 0.F}, {x + 0.5F * w, static_cast<float>(rng.uniform(-0.3, 1.1)), h},
              crates[k % crates.size()]);
  }
  m.add_cylinder({0.F, 0.F}, 0.9F, 0.F, 3.5F, 20, pillar);
  for (int k = 0; k < 30; ++k) {  // crates and shelves along the walls
    const int side = k % 4;
    const auto u = static_cast<float>(rng.uniform(-0.9, 0.9));
    const auto w = static_cast<float>(rng.uniform(0.6, 2.0));
    const auto d = static_cast<float>(rng.uniform(0.6, 1.6));
    const auto h = static_cast<float>(rng.uniform(0.5, 3.0));
    V3 c = side < 2 ? V3(u * (X - 2.F), (side == 0 ? -1.F : 1.F) * (Y - 0.5F * d - 0.1F), 0.F)
                    : V3((side == 2 ? -1.F : 1.F) * (X - 0.5F * d - 0.1F), u * (Y - 2.F), 0.F);
    const V3 half = side < 2 ? V3(0.5F * w, 0.5F * d, 0.F) : V3(0.5F * d, 0.5F * w, 0.F);
    m.add_box(c - half, c + half + V3(0, 0, h), crates[static_cast<std::size_t>(k) % crates.size()]);
  }
  ellipse_path(s.trajectory, 10.0, 4.5, 1.5);
  walking(s.trajectory, s.config.motion.shake);
  s.hints.voxel_size_m = 0.5;
  s.description = "indoor hall 36x24x8 m, pillars, crates, beams; walking loop; constant light";
}

SimConfig quad_defaults() {
  SimConfig c;
  c.motion.speed_mps = 1.6;
  c.lidar.T_imu_lidar = default_T_imu_lidar(false);
  c.camera.T_cam_lidar = default_T_cam_lidar();
  c.camera.exposure_s = 0.002;
  c.camera.ae_rate = 0.35;
  auto& l = c.illumination;
  l.ambient = 0.35;
  l.sky = 3.0;
  l.sun = 2.6;
  l.sun_azimuth_deg = 205.0;
  l.sun_elevation_deg = 32.0;
  l.sun_shadows = true;
  l.overexposure = 0.6;
  l.overexposure_s = {17.0, 19.5, 37.0, 40.0, 50.0, 51.5};
  return c;
}

void build_quad(Scenario& s) {
  Mesh& m = s.mesh;
  Rng rng(hash_key(s.config.seed, static_cast<std::uint64_t>(NoiseStream::kWorld)));
  const auto ground = m.add_material(material(0.4F, 0.5F, 1.2F, 0.4F, 0.35F, {1.0F, 0.97F, 0.92F}));
  const auto lawn = m.add_material(material(0.28F, 0.7F, 0.9F, 0.3F, 0.45F, {0.7F, 1.1F, 0.6F}));
  const auto stone = m.add_material(material(0.6F, 0.45F, 3.0F, 0.45F, 0.55F, {1.05F, 1.0F, 0.85F}));
  const auto glass = m.add_material(material(0.12F, 0.3F, 1.0F, 0.1F, 0.08F, {0.8F, 0.9F, 1.0F}));
  const auto wood = m.add_material(material(0.35F, 0.6F, 0.4F, 0.2F, 0.4F, {1.1F, 0.85F, 0.6F}));
  const float X = 24.F, Y = 16.F;
  m.add_quad({-40, -30, 0}, {40, -30, 0}, {40, 30, 0}, {-40, 30, 0}, ground);
  m.add_box({-9.F, -3.F, 0.F}, {9.F, 3.F, 0.05F}, lawn);
  const float heights[4] = {14.F, 17.F, 12.F, 15.F};
  m.add_box({-30.F, -30.F, 0.F}, {30.F, -Y, heights[0]}, stone);
  m.add_box({-30.F, Y, 0.F}, {30.F, 30.F, heights[1]}, stone);
  m.add_box({-30.F, -Y, 0.F}, {-X, Y, heights[2]}, stone);
  m.add_box({X, -Y, 0.F}, {30.F, Y, heights[3]}, stone);
  // Windows, ledges and pilasters on the four inner facades.
  for (int side = 0; side < 4; ++side) {
    const bool along_x = side < 2;
    const float len = along_x ? X : Y;
    const float sign = (side % 2 == 0) ? -1.F : 1.F;
    const float face = sign * (along_x ? Y : X);
    const float top = heights[side];
    for (float z = 3.5F; z < top - 1.F; z += 3.5F) {
      const V3 lo = along_x ? V3(-X, face - 0.25F, z - 0.2F) : V3(face - 0.25F, -Y, z - 0.2F);
      const V3 hi = along_x ? V3(X, face + 0.25F, z) : V3(face + 0.25F, Y, z);
      m.add_box(lo, hi, stone);
      for (float u = -len + 2.F; u < len - 1.5F; u += 3.F) {
        const float out = 0.12F;  // window frames stand out of the wall
        const V3 a = along_x ? V3(u, face - out, z - 2.6F) : V3(face - out, u, z - 2.6F);
        const V3 b = along_x ? V3(u + 1.4F, face + out, z - 0.8F) : V3(face + out, u + 1.4F, z - 0.8F);
        m.add_box(a, b, glass);
      }
    }
    for (float u = -len; u <= len; u += 9.F) {
      const V3 lo = along_x ? V3(u - 0.3F, face - 0.35F, 0.F) : V3(face - 0.35F, u - 0.3F, 0.F);
      const V3 hi = along_x ? V3(u + 0.3F, face + 0.35F, top) : V3(face + 0.35F, u + 0.3F, top);
      m.add_box(lo, hi, stone);
    }
  }
  for (int k = 0; k < 8; ++k) {  // trees and benches around the lawn
    const double ang = 2 * M_PI * (k + rng.uniform(0.0, 0.5)) / 8.0;
    const auto cx = static_cast<float>(19.0 * std::cos(ang)), cy = static_cast<float>(11.5 * std::sin(ang));
    m.add_cylinder({cx, cy}, 0.25F, 0.F, 3.0F, 10, wood);
    m.add_box({cx - 1.6F, cy - 1.6F, 3.0F}, {cx + 1.6F, cy + 1.6F, 5.5F}, lawn);
    const auto bx = static_cast<float>(11.0 * std::cos(ang + 0.4)), by = static_cast<float>(5.0 * std::sin(ang + 0.4));
    m.add_box({bx - 0.9F, by - 0.3F, 0.F}, {bx + 0.9F, by + 0.3F, 0.5F}, wood);
  }
  ellipse_path(s.trajectory, 15.0, 8.0, 1.4);
  auto& t = s.trajectory;
  const double sh = s.config.motion.shake;
  walking(t, 1.6 * sh);
  t.shake_angles[0].push_back({0.05 * sh, 2 * M_PI * 3.3, 0.3});
  t.shake_angles[1].push_back({0.04 * sh, 2 * M_PI * 4.1, 1.3});
  t.shake_angles[2].push_back({0.05 * sh, 2 * M_PI * 2.7, 2.3});
  t.shake_pos[0].push_back({0.01 * sh, 2 * M_PI * 5.3, 0.0});
  const double tu = s.config.motion.turns;
  for (double c : {6.0, 14.0, 23.0, 31.0, 44.0, 53.0}) {  // whip turns and back
    const double amp = (static_cast<int>(c) % 2 == 0 ? 1.0 : -1.0) * rng.uniform(0.7, 1.2) * tu;
    t.pulses.push_back({0, amp, c, 0.12});
    t.pulses.push_back({0, -amp, c + rng.uniform(1.0, 2.0), 0.15});
  }
  for (double c : {9.5, 27.0, 47.0}) {  // look up at the facades / sky and back
    t.pulses.push_back({1, -0.55 * tu, c, 0.15});
    t.pulses.push_back({1, 0.55 * tu, c + 1.6, 0.18});
  }
  s.hints.voxel_size_m = 0.5;
  s.hints.max_range_m = 100.0;
  s.description = "courtyard 48x32 m between 12-17 m facades; fast handheld loop with whip turns; sun and shade";
}

}  // namespace hylivo::sim::detail
