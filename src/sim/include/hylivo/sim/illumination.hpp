#pragma once
// Illumination model: ambient light, a sun with optional shadows and moving
// cloud shadows, lights fixed in the world (switchable), a headlamp carried with
// the camera (cone, inverse-square falloff), and global effects over time:
// sunset-like ramp, sudden switches, a low-light section, over-bright bursts.
// Surfaces are Lambertian: radiance = albedo * irradiance.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <hylivo/sim/raycaster.hpp>
#include <hylivo/sim/sim_config.hpp>
#include <hylivo/sim/texture.hpp>

namespace hylivo::sim {

/// The lighting of one instant, resolved for fast per-pixel evaluation.
struct LightState {
  float ambient = 0.F;
  float sun = 0.F;
  Eigen::Vector3f sun_dir = Eigen::Vector3f::UnitZ();  ///< towards the sun
  float sky = 0.F;
  std::vector<Eigen::Vector4f> lights;  ///< active lights: xyz, intensity
  Eigen::Vector3f lamp_pos = Eigen::Vector3f::Zero();
  Eigen::Vector3f lamp_axis = Eigen::Vector3f::UnitZ();
  float lamp = 0.F;
  float cloud_shift = 0.F;  ///< cloud field offset (m) along x
};

class Illumination {
 public:
  /// `shadows` (may be null) answers sun shadow rays when sun_shadows is set.
  Illumination(const IlluminationConfig& config, std::uint64_t seed, const RayCaster* shadows);

  /// Global factor on the environment light at time t (ramp, switches).
  [[nodiscard]] double environment_factor(double t) const;
  /// Global factor on all light (low-light section, over-bright bursts).
  [[nodiscard]] double global_factor(double t) const;
  /// The factor on every light source at t: global_factor, times
  /// environment_factor where no headlamp shines (the lamp ignores the
  /// environment's ramp and switches). With exposure and gain it gives the
  /// brightness change an estimator's global inverse exposure τ can model:
  /// τ ∝ 1 / (exposure · gain · uniform_factor) for surfaces lit steadily
  /// otherwise. Lights switched one by one and cloud shadows are local.
  [[nodiscard]] double uniform_factor(double t) const;
  /// Lighting at time t with the camera (headlamp) at T_world_cam.
  [[nodiscard]] LightState at(double t, const Eigen::Isometry3d& T_world_cam) const;
  /// Irradiance at world point p with unit normal n (facing the viewer).
  [[nodiscard]] float irradiance(const LightState& s, const Eigen::Vector3f& p, const Eigen::Vector3f& n) const;

 private:
  [[nodiscard]] float cloud_factor(const LightState& s, const Eigen::Vector3f& p) const;
  IlluminationConfig config_;
  Texture clouds_;
  const RayCaster* shadows_;
  float cos_inner_, cos_outer_;
};

}  // namespace hylivo::sim
