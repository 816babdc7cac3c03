// corridor: a straight corridor of six exact planes (LiDAR-degenerate along its
// axis by construction), richly textured, with ceiling lamps that switch off and
// on abruptly while a headlamp stays on, and a low-light section.
#include <algorithm>
#include <array>
#include <cmath>

#include <hylivo/common/error.hpp>
#include <hylivo/sim/rng.hpp>
#include <hylivo/sim/scenario.hpp>

namespace hylivo::sim::detail {
namespace {

using V3 = Eigen::Vector3f;

constexpr float kSegmentM = 20.F;  ///< one surface finish per 20 m of wall, floor and ceiling
/// Lamp intensity that gives the default switch factor (6.5) against the headlamp
/// and ambient below; measured on rendered frames (mean DN lamps on / off).
constexpr double kLampIntensity = 4.0;
constexpr double kDefaultSwitchFactor = 6.5;

/// Surface finishes: posters, brick, concrete, metal, tiles (albedo, contrast, scale, stains, LiDAR refl.).
Material finish(int kind, Rng& rng) {
  Material m;
  const auto jitter = [&rng](double a, double b) { return static_cast<float>(rng.uniform(a, b)); };
  switch (kind) {
    case 0:  // posters: bright, high contrast, fine detail
      m.albedo = V3(jitter(0.5, 0.7), jitter(0.45, 0.65), jitter(0.4, 0.6));
      m.contrast = 0.85F, m.scale_m = 0.6F, m.stains = 0.5F, m.reflectivity = 0.55F;
      break;
    case 1:  // brick
      m.albedo = V3(0.55F, 0.32F, 0.24F) * jitter(0.9, 1.1);
      m.contrast = 0.6F, m.scale_m = 0.35F, m.stains = 0.35F, m.reflectivity = 0.35F;
      break;
    case 2:  // concrete
      m.albedo = V3::Constant(jitter(0.42, 0.52));
      m.contrast = 0.45F, m.scale_m = 1.5F, m.stains = 0.55F, m.reflectivity = 0.45F;
      break;
    case 3:  // metal panels
      m.albedo = V3(0.5F, 0.52F, 0.56F) * jitter(0.9, 1.1);
      m.contrast = 0.4F, m.scale_m = 0.8F, m.stains = 0.25F, m.reflectivity = 0.6F;
      break;
    default:  // tiles
      m.albedo = V3(0.6F, 0.6F, 0.55F) * jitter(0.9, 1.05);
      m.contrast = 0.55F, m.scale_m = 0.25F, m.stains = 0.3F, m.reflectivity = 0.5F;
      break;
  }
  return m;
}

/// Lamp toggles: each switch-off and its switch-on, and the low-light section (lamps off throughout).
std::vector<double> lamp_toggles(const SimConfig& c) {
  const CorridorConfig& k = c.corridor;
  if (k.lamps_off_s.size() != k.lamps_dark_s.size()) {
    fail(ErrorCode::kConfig, "sim: corridor.lamps_off_s has {} times but corridor.lamps_dark_s {} durations",
         k.lamps_off_s.size(), k.lamps_dark_s.size());
  }
  std::vector<std::pair<double, double>> dark;
  for (std::size_t i = 0; i < k.lamps_off_s.size(); ++i) {
    if (!(k.lamps_dark_s[i] > 0.0)) {
      fail(ErrorCode::kConfig, "sim: corridor.lamps_dark_s[{}] = {} must be > 0", i, k.lamps_dark_s[i]);
    }
    dark.emplace_back(k.lamps_off_s[i], k.lamps_off_s[i] + k.lamps_dark_s[i]);
  }
  const IlluminationConfig& l = c.illumination;
  if (l.low_light > 0.0 && l.low_light_end_s > l.low_light_start_s) {
    dark.emplace_back(l.low_light_start_s, l.low_light_end_s);
  }
  std::sort(dark.begin(), dark.end());
  std::vector<double> toggles;
  for (std::size_t i = 0; i < dark.size(); ++i) {
    if (i > 0 && dark[i].first <= dark[i - 1].second) {
      fail(ErrorCode::kConfig, "sim: corridor: dark periods [{}, {}] and [{}, {}] s overlap; fix corridor.lamps_*",
           dark[i - 1].first, dark[i - 1].second, dark[i].first, dark[i].second);
    }
    toggles.push_back(dark[i].first);
    toggles.push_back(dark[i].second);
  }
  return toggles;
}

}  // namespace

SimConfig corridor_defaults() {
  SimConfig c;
  c.duration_s = 40.0;
  c.motion.speed_mps = 1.3;
  c.lidar.T_imu_lidar = default_T_imu_lidar(false);
  c.lidar.max_range_m = 50.0;
  c.camera.T_cam_lidar = default_T_cam_lidar();
  c.camera.rate_hz = 10.0;
  c.camera.offset_s = 0.0637;  // exposures end 32 ms before the lamps' switches at whole tenths begin
  c.camera.auto_exposure = false;  // the switches reach the image unchanged: no gain change
  c.camera.exposure_s = 0.008;
  c.camera.gain = 1.0;
  auto& l = c.illumination;
  l.ambient = 0.06;
  l.sky = 0.0;
  l.headlamp = 3.6;
  l.headlamp_cone_deg = 35.0;
  l.light_switch_s = 0.04;
  l.low_light = 0.523;  // 10^(-2·0.523) = 0.09 of the headlamp (the lamps are off)
  l.low_light_start_s = 17.5;
  l.low_light_end_s = 22.5;
  l.low_light_edge_s = 0.04;
  return c;
}

SimConfig corridor_shake_defaults() {
  SimConfig c = corridor_defaults();
  c.corridor.lamps_off_s.clear();  // steady light: only the motion is hard
  c.corridor.lamps_dark_s.clear();
  c.illumination.low_light = 0.0;
  c.motion.aggressive = 1.0;       // bursts up to 3 rad/s
  c.camera.exposure_s = 0.010;     // 3 rad/s x 400 px x 10 ms: streaks up to 12 px
  c.camera.max_subexposures = 24;
  c.camera.blur_step_px = 0.75;
  return c;
}

void build_corridor(Scenario& s) {
  SimConfig& c = s.config;
  const CorridorConfig& k = c.corridor;
  if (!(k.width_m > 1.0) || !(k.height_m > 2.0) || !(k.lamp_spacing_m > 0.5) || !(k.switch_factor >= 1.0)) {
    fail(ErrorCode::kConfig, "sim: corridor needs width_m > 1, height_m > 2, lamp_spacing_m > 0.5 and "
                             "switch_factor >= 1");
  }
  // The path runs along +x from x = 0; the end walls stay end_clearance_m beyond both of its ends.
  const double path_m = c.motion.speed_mps * std::max(c.duration_s - c.motion.rest_s, 0.0);
  const auto x0 = static_cast<float>(-k.end_clearance_m);
  const auto x1 = static_cast<float>(path_m + k.end_clearance_m);
  const auto Y = static_cast<float>(0.5 * k.width_m), H = static_cast<float>(k.height_m);
  Mesh& m = s.mesh;
  Rng rng(hash_key(c.seed, static_cast<std::uint64_t>(NoiseStream::kWorld)));
  const auto end_wall = m.add_material(finish(2, rng));
  m.add_quad({x0, -Y, 0}, {x0, Y, 0}, {x0, Y, H}, {x0, -Y, H}, end_wall);
  m.add_quad({x1, -Y, 0}, {x1, -Y, H}, {x1, Y, H}, {x1, Y, 0}, end_wall);
  // Floor, ceiling and both walls in 20 m segments of one finish each; every segment
  // lies in its surface's plane, so the point-to-plane information along x is zero.
  for (float a = x0; a < x1; a += kSegmentM) {
    const float b = std::min(a + kSegmentM, x1);
    const int base = std::min(static_cast<int>(rng.uniform(0.0, 5.0)), 4);
    constexpr std::array<int, 5> kFloor{2, 4, 1, 2, 4}, kCeiling{2, 3, 4, 3, 2};  // no posters there
    const auto floor = m.add_material(finish(kFloor[static_cast<std::size_t>(base)], rng));
    const auto ceiling = m.add_material(finish(kCeiling[static_cast<std::size_t>(base)], rng));
    const auto left = m.add_material(finish(base, rng));
    const auto right = m.add_material(finish((base + 1) % 5, rng));
    m.add_quad({a, -Y, 0}, {b, -Y, 0}, {b, Y, 0}, {a, Y, 0}, floor);
    m.add_quad({a, -Y, H}, {a, Y, H}, {b, Y, H}, {b, -Y, H}, ceiling);
    m.add_quad({a, -Y, 0}, {a, -Y, H}, {b, -Y, H}, {b, -Y, 0}, right);
    m.add_quad({a, Y, 0}, {b, Y, 0}, {b, Y, H}, {a, Y, H}, left);
  }
  // Lamps flush in the ceiling, all on one circuit.
  const std::vector<double> toggles = lamp_toggles(c);
  const double intensity = kLampIntensity * (k.switch_factor - 1.0) / (kDefaultSwitchFactor - 1.0);
  c.illumination.lights.clear();
  for (double x = x0 + 0.5 * k.lamp_spacing_m; x < x1; x += k.lamp_spacing_m) {
    PointLight p;
    p.position = {x, 0.0, H - 0.02};
    p.intensity = intensity;
    p.toggle_s = toggles;
    c.illumination.lights.push_back(p);
  }
  if (c.camera.gain_steps.empty() && c.illumination.low_light > 0.0) {
    c.camera.gain_steps = {c.illumination.low_light_start_s, k.low_light_gain, c.illumination.low_light_end_s,
                           c.camera.gain};
  }

  auto& t = s.trajectory;
  t.origin = {0.0, 0.0, 1.5};
  t.linear = Eigen::Vector3d::UnitX();
  t.path[1] = {{0.4, 2 * M_PI / 20.0, 0.0}};  // ±0.4 m sway over 20 m
  t.follow_heading = true;
  const double sh = c.motion.shake;
  t.shake_pos[2] = {{0.03 * sh, 2 * M_PI * 1.8, 0.0}};   // walking bob
  t.shake_pos[1] = {{0.015 * sh, 2 * M_PI * 0.9, 0.4}};  // step sway
  // Looking around: with the path heading (±7°) the yaw stays within ±10°.
  t.shake_angles[0] = {{0.06 * sh, 2 * M_PI * 0.11, 0.0}, {0.01 * sh, 2 * M_PI * 0.9, 1.0}};
  t.shake_angles[1] = {{0.05 * sh, 2 * M_PI * 0.19, 0.5}, {0.008 * sh, 2 * M_PI * 1.8, 0.2}};
  t.shake_angles[2] = {{0.012 * sh, 2 * M_PI * 0.9, 2.0}};
  s.hints.voxel_size_m = 0.5;
  s.hints.max_range_m = 100.0;
  s.description = c.scenario == "corridor_shake"
                      ? "the corridor in steady light, carried with aggressive handheld shaking in bursts (up to "
                        "3 rad/s) and a 10 ms exposure: motion blur"
                      : "straight corridor of six exact planes (LiDAR-degenerate along its axis, end walls beyond "
                        "the LiDAR's reach), textured in 20 m segments; headlamp, ceiling lamps switching off and "
                        "on, low light";
}

}  // namespace hylivo::sim::detail
