#pragma once
// The built-in scenarios (geometry, trajectory, sensor set-up and light):
//   steady  indoor hall, walking, constant good light (the control)
//   quad    courtyard between facades, fast handheld motion, sun/shade HDR, over-bright bursts
//   cave    irregular tunnel with long smooth stretches (translation along the axis
//           unobservable by point-to-plane), headlamp, switching lights, low light
//   valley  aerial, 20-40 m over hilly and nearly flat terrain, down-looking camera,
//           Livox-like LiDAR, cloud shadows, brightness ramp
//   corridor straight corridor of six exact planes (no point-to-plane information
//           along its axis), rich texture, headlamp, ceiling lamps switching off/on
//           (×6.5 between two frames), low light
//   corridor_shake the same corridor in steady light, carried with aggressive handheld
//           shaking in bursts (up to 3 rad/s) and a 10 ms exposure: motion blur up to ≈ 12 px
//   hall    small hall, handheld loop; biased IMU, rear sector blocked (LIO onset)
//   tunnel  straight smooth tunnel with 3 cabinets (LIO weak along the axis)
// Coordinates of a scenario ("scene frame") are arbitrary; the simulator writes
// the ground truth in the world frame of docs/conventions.md (origin at the
// start position, yaw of the start pose, z up).
#include <string>
#include <vector>

#include <Eigen/Core>

#include <hylivo/sim/mesh.hpp>
#include <hylivo/sim/rng.hpp>
#include <hylivo/sim/sim_config.hpp>
#include <hylivo/sim/trajectory.hpp>

namespace hylivo::sim {

/// Hints for the `hylivo run` config written next to the sequence.
struct RunHints {
  double voxel_size_m = 0.5;
  bool local_map = false;
  double blind_m = 0.5;
  double max_range_m = 100.0;
};

struct Scenario {
  SimConfig config;
  Mesh mesh;
  TrajectorySpec trajectory;
  RunHints hints;
  std::string description;
};

std::vector<std::string> scenario_names();
/// The defaults of a scenario (throws kUsage naming the valid scenarios).
SimConfig scenario_defaults(const std::string& name);
/// Geometry, trajectory and hints for a (possibly overridden) config; seeded by config.seed.
Scenario build_scenario(const SimConfig& config);

/// Default extrinsics: LiDAR on top of the IMU, camera below/in front of the
/// LiDAR looking along its x axis; small realistic rotations.
Eigen::Matrix4d default_T_imu_lidar(bool looking_down);
Eigen::Matrix4d default_T_cam_lidar();

namespace detail {
/// A surface finish: mean grey × tint, texture contrast, coarsest scale (m), stains, LiDAR reflectivity.
Material material(float grey, float contrast, float scale, float stains, float refl,
                  const Eigen::Vector3f& tint = Eigen::Vector3f(1.F, 1.F, 1.F));
/// A closed room [-X, X] x [-Y, Y] x [0, H] seen from inside (floor, ceiling, four walls).
void add_room(Mesh& m, float X, float Y, float H, std::uint16_t floor, std::uint16_t ceiling, std::uint16_t wall);
/// Four random crate finishes (draws from `rng`, so a scenario's world stays seeded).
std::vector<std::uint16_t> crate_materials(Mesh& m, Rng& rng);
SimConfig steady_defaults();
SimConfig quad_defaults();
SimConfig cave_defaults();
SimConfig valley_defaults();
SimConfig corridor_defaults();
SimConfig corridor_shake_defaults();
void build_steady(Scenario& s);
void build_quad(Scenario& s);
void build_cave(Scenario& s);
void build_valley(Scenario& s);
/// May complete s.config (the corridor's lamps follow its length and corridor.* keys).
void build_corridor(Scenario& s);
SimConfig hall_defaults();    // scenarios_lio.cpp
SimConfig tunnel_defaults();
void build_hall(Scenario& s);
void build_tunnel(Scenario& s);
/// `motion.aggressive`: bursts of fast handheld shaking added to any scenario's trajectory (seeded).
void add_aggressive_bursts(Scenario& s);
}  // namespace detail

}  // namespace hylivo::sim
