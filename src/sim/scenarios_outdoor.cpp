// cave (tunnel with smooth stretches) and valley (aerial over terrain) scenarios.
#include <algorithm>
#include <cmath>

#include <hylivo/sim/rng.hpp>
#include <hylivo/sim/scenario.hpp>
#include <hylivo/sim/texture.hpp>

namespace hylivo::sim::detail {
namespace {

using V3 = Eigen::Vector3f;

constexpr int kRingVertices = 28;
constexpr float kTunnelRadius = 2.6F;
constexpr float kFloorDepth = 1.5F;     ///< floor below the tunnel axis
constexpr float kChamberEnd = 8.F;      ///< the start chamber spans [-12, 8]
constexpr float kSmoothLength = 70.F;   ///< smooth (LiDAR-degenerate) stretch
constexpr float kRoughLength = 15.F;    ///< irregular section between stretches

/// Irregular intervals along the tunnel axis x: the start chamber, then one every period.
std::vector<std::pair<float, float>> rough_intervals(float x_end) {
  std::vector<std::pair<float, float>> out{{-12.F, kChamberEnd}};
  for (float a = kChamberEnd + kSmoothLength; a < x_end; a += kSmoothLength + kRoughLength) {
    out.emplace_back(a, a + kRoughLength);
  }
  return out;
}

float smooth01(float x) {
  const float t = std::clamp(x, 0.F, 1.F);
  return t * t * (3.F - 2.F * t);
}

/// Irregularity weight: 0 in smooth stretches, 1 inside irregular sections.
float roughness(float x, const std::vector<std::pair<float, float>>& rough) {
  float w = 0.F;
  for (const auto& [a, b] : rough) w = std::max(w, smooth01((x - a) / 3.F) * smooth01((b - x) / 3.F));
  return w;
}

/// Cross-section of the tunnel at x. With w = 0 every ring is identical, so the
/// smooth stretches are exact prisms: all wall normals are orthogonal to the axis.
std::vector<V3> tunnel_ring(float x, float w, bool chamber, const std::array<float, 6>& ph) {
  std::vector<V3> ring(kRingVertices);
  const float yc = 0.6F * w * std::sin(x / 4.F + ph[0]);
  const float zc = 0.3F * w * std::sin(x / 5.F + ph[1]);
  const float scale = chamber ? 1.F + 0.45F * w : 1.F;
  for (int k = 0; k < kRingVertices; ++k) {
    const float th = 6.2831853F * static_cast<float>(k) / kRingVertices;
    const float base = 1.F + 0.1F * std::cos(2.F * th) + 0.05F * std::sin(3.F * th + 1.F) + 0.03F * std::cos(5.F * th + 2.F);
    const float bump = 0.5F * std::sin(2.F * th + x / 1.3F + ph[2]) + 0.35F * std::sin(3.F * th - x / 0.9F + ph[3]) +
                       0.25F * std::sin(5.F * th + x / 0.6F + ph[4]) + 0.2F * std::sin(7.F * th - x / 0.4F + ph[5]);
    const float r = kTunnelRadius * scale * base * (1.F + 0.22F * w * bump);
    const float z = std::max(zc + r * std::sin(th), zc - kFloorDepth * scale);
    ring[k] = V3(x, yc + r * std::cos(th), z);
  }
  return ring;
}

void add_cap(Mesh& m, const std::vector<V3>& ring, std::uint16_t mat) {
  V3 c = V3::Zero();
  for (const auto& v : ring) c += v;
  c /= static_cast<float>(ring.size());
  for (std::size_t k = 0; k < ring.size(); ++k) m.add_triangle(c, ring[k], ring[(k + 1) % ring.size()], mat);
}

}  // namespace

SimConfig cave_defaults() {
  SimConfig c;
  c.motion.speed_mps = 1.0;
  c.lidar.T_imu_lidar = default_T_imu_lidar(false);
  c.camera.T_cam_lidar = default_T_cam_lidar();
  c.camera.exposure_s = 0.015;
  c.camera.gain = 2.0;
  auto& l = c.illumination;
  l.ambient = 0.03;
  l.sky = 0.0;
  l.headlamp = 4.0;
  l.headlamp_cone_deg = 38.0;
  for (int i = 0; i < 12; ++i) {
    PointLight p;
    p.position = {6.0 + 12.0 * i, 0.0, 1.8};
    p.intensity = 5.0;
    p.on = i % 3 != 1;
    if (i == 1) p.toggle_s = {12.0, 24.0};
    if (i == 2) p.toggle_s = {20.0};
    if (i == 3) p.toggle_s = {28.0, 36.0};
    c.illumination.lights.push_back(p);
  }
  l.switches = 0.7;
  l.switch_s = {31.0, 34.5};
  l.low_light = 0.7;
  l.low_light_start_s = 44.0;
  l.low_light_end_s = 50.0;
  return c;
}

void build_cave(Scenario& s) {
  Mesh& m = s.mesh;
  Rng rng(hash_key(s.config.seed, static_cast<std::uint64_t>(NoiseStream::kWorld)));
  std::array<float, 6> ph{};
  for (auto& p : ph) p = static_cast<float>(rng.uniform(0.0, 6.2831853));
  Material rock;
  rock.albedo = V3(0.32F, 0.3F, 0.27F);
  rock.contrast = 0.7F;
  rock.scale_m = 3.F;
  rock.stains = 0.5F;
  rock.reflectivity = 0.12F;
  const auto mat = m.add_material(rock);
  const float x_end = static_cast<float>(s.config.motion.speed_mps * s.config.duration_s) + 40.F;
  const auto rough = rough_intervals(x_end);
  std::vector<std::vector<V3>> rings;
  for (const auto& [a, b] : rough) {
    // Rings every 0.5 m through an irregular section; a smooth stretch is the single
    // long prism between the last ring of one section and the first of the next.
    for (float x = a; x <= b + 1e-3F; x += 0.5F) {
      rings.push_back(tunnel_ring(x, roughness(x, rough), a < 0.F, ph));
    }
  }
  m.add_tube(rings, mat);
  add_cap(m, rings.front(), mat);
  add_cap(m, rings.back(), mat);

  auto& t = s.trajectory;
  t.origin = {0.0, 0.0, 0.1};
  t.linear = Eigen::Vector3d::UnitX();
  t.path[1] = {{0.25, 1.0 / 7.0, 0.0}};
  t.path[2] = {{0.05, 1.0 / 5.0, 0.0}};
  t.follow_heading = true;
  const double sh = s.config.motion.shake;
  t.shake_pos[2] = {{0.025 * sh, 2 * M_PI * 1.7, 0.0}};
  t.shake_pos[1] = {{0.015 * sh, 2 * M_PI * 0.85, 0.4}};
  t.shake_angles[0] = {{0.25 * sh, 2 * M_PI * 0.09, 0.0}, {0.01 * sh, 2 * M_PI * 0.85, 1.0}};
  t.shake_angles[1] = {{0.08 * sh, 2 * M_PI * 0.17, 0.5}, {0.008 * sh, 2 * M_PI * 1.7, 0.2}};
  t.shake_angles[2] = {{0.012 * sh, 2 * M_PI * 0.85, 2.0}};
  s.hints.voxel_size_m = 0.5;
  s.description = "irregular tunnel: start chamber, then 70 m smooth stretches (LiDAR-degenerate along the axis) "
                  "between 15 m irregular sections; headlamp, switching lights, low light";
}

SimConfig valley_defaults() {
  SimConfig c;
  c.motion.speed_mps = 6.0;
  c.lidar.kind = LidarKind::kLivox;
  c.lidar.max_range_m = 450.0;
  c.lidar.min_range_m = 1.0;
  c.lidar.range_noise_m = 0.02;
  c.lidar.T_imu_lidar = default_T_imu_lidar(true);
  c.camera.T_cam_lidar = default_T_cam_lidar();
  c.camera.exposure_s = 0.002;
  c.camera.max_exposure_s = 0.01;
  c.topics.lidar = "/livox/lidar";
  auto& l = c.illumination;
  l.ambient = 0.5;
  l.sky = 2.5;
  l.sun = 2.2;
  l.sun_elevation_deg = 50.0;
  l.clouds = 0.7;
  l.ramp = 0.6;
  l.ramp_start_s = 20.0;
  l.ramp_end_s = 55.0;
  return c;
}

void build_valley(Scenario& s) {
  Mesh& m = s.mesh;
  const Texture relief(hash_key(s.config.seed, static_cast<std::uint64_t>(NoiseStream::kWorld)));
  Material grass;
  grass.albedo = V3(0.22F, 0.3F, 0.15F);
  grass.contrast = 0.8F;
  grass.scale_m = 24.F;
  grass.stains = 0.45F;
  grass.reflectivity = 0.25F;
  const auto mat = m.add_material(grass);
  const float length = static_cast<float>(s.config.motion.speed_mps * s.config.duration_s);
  // Hilly at the start and the end, nearly flat in the middle third of the flight.
  const float flat_a = 0.35F * length, flat_b = 0.7F * length;
  auto height = [&](float x, float y) {
    const float hilly = 1.F - smooth01((x - flat_a) / 40.F) * smooth01((flat_b - x) / 40.F);
    const float hills = 7.F * std::sin(x / 37.F + 0.3F) * std::cos(y / 53.F) + 4.F * std::sin(x / 19.F + y / 23.F) +
                        5.F * relief.value_noise(x / 60.F, y / 60.F, 1U) + 2.F * relief.value_noise(x / 15.F, y / 15.F, 2U);
    const float ripple = 0.25F * relief.value_noise(x / 30.F, y / 30.F, 3U);
    return hilly * hills + ripple;
  };
  m.add_height_field(-150.F, length + 150.F, -200.F, 200.F, 4.F, height, mat);
  Material roof = grass;
  roof.albedo = V3(0.5F, 0.35F, 0.3F);
  roof.scale_m = 3.F;
  roof.reflectivity = 0.4F;
  const auto roof_mat = m.add_material(roof);
  Rng rng(hash_key(s.config.seed, static_cast<std::uint64_t>(NoiseStream::kWorld)));
  for (int k = 0; k < 14; ++k) {  // a few barns: weak vertical structure
    const auto x = static_cast<float>(rng.uniform(-50.0, length + 50.0));
    const auto y = static_cast<float>(rng.uniform(-80.0, 80.0));
    const float z = height(x, y);
    m.add_box({x - 6.F, y - 4.F, z - 1.F}, {x + 6.F, y + 4.F, z + 5.F}, roof_mat);
  }
  auto& t = s.trajectory;
  t.origin = {0.0, 0.0, 32.0};
  t.linear = Eigen::Vector3d::UnitX();
  t.path[1] = {{25.0, 1.0 / 90.0, 0.0}};
  t.path[2] = {{2.0, 1.0 / 70.0, 0.0}};
  t.follow_heading = true;
  const double sh = s.config.motion.shake;
  t.shake_angles[1] = {{0.02 * sh, 2 * M_PI * 0.7, 0.0}};
  t.shake_angles[2] = {{0.025 * sh, 2 * M_PI * 1.1, 1.0}};
  t.shake_pos[2] = {{0.15 * sh, 2 * M_PI * 0.4, 0.0}};
  s.hints.voxel_size_m = 2.0;
  s.hints.local_map = true;
  s.hints.blind_m = 1.0;
  s.hints.max_range_m = 300.0;
  s.description = "aerial flight 20-45 m above terrain (hilly, then nearly flat, then hilly), down-looking camera "
                  "and Livox-like LiDAR; clouds and a brightness ramp";
}

}  // namespace hylivo::sim::detail
