#pragma once
// Everything the simulator can be told (YAML / `--set key=value`). Each
// scenario starts from these defaults and changes some; the keys are
// documented in docs/sim.md and `hylivo sim --help`.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/calibration.hpp>
#include <hylivo/io/bag_writer.hpp>

namespace hylivo::sim {

enum class LidarKind { kSpinning, kLivox };
constexpr auto enum_names(LidarKind) {
  return std::array{std::pair{LidarKind::kSpinning, "spinning"}, std::pair{LidarKind::kLivox, "livox"}};
}
enum class PixelEncoding { kMono8, kBgr8 };
constexpr auto enum_names(PixelEncoding) {
  return std::array{std::pair{PixelEncoding::kMono8, "mono8"}, std::pair{PixelEncoding::kBgr8, "bgr8"}};
}

struct MotionConfig {
  double rest_s = 2.0;         ///< at rest at the start
  double ramp_s = 2.0;         ///< speed-up time after the rest (quintic smooth step)
  double speed_mps = 1.2;      ///< path speed
  double shake = 1.0;          ///< scale of the handheld shaking (0: none)
  double turns = 1.0;          ///< scale of the abrupt rotations (0: none)
  double aggressive = 0.0;     ///< severity of aggressive handheld bursts (0 none; 1: peak_rate_rad_s)
  double peak_rate_rad_s = 3.0;  ///< the bursts' largest angular rate at severity 1
  double burst_s = 2.5;        ///< mean length of one burst of shaking
  double calm_s = 2.5;         ///< mean calm time between bursts
};
template <class V>
void fields(V& v, MotionConfig& c) {
  v("rest_s", c.rest_s, "seconds at rest at the start (>= 2)");
  v("ramp_s", c.ramp_s, "seconds from rest to full speed (quintic; the shaking fades in over the same time)");
  v("speed_mps", c.speed_mps, "path speed (m/s)");
  v("shake", c.shake, "severity of handheld shaking (0 none, 1 scenario default)");
  v("turns", c.turns, "severity of abrupt rotations (0 none, 1 scenario default)");
  v("aggressive", c.aggressive, "severity of aggressive handheld shaking in bursts (0 none; 1: up to peak_rate_rad_s)");
  v("peak_rate_rad_s", c.peak_rate_rad_s, "largest angular rate of the bursts at severity 1 (rad/s)");
  v("burst_s", c.burst_s, "mean length of a burst of aggressive shaking (s)");
  v("calm_s", c.calm_s, "mean calm time between bursts (s)");
}

struct ImuSimConfig {
  double rate_hz = 200.0;
  double gyro_noise = 1.7e-3;        ///< rad/s/sqrt(Hz)
  double accel_noise = 2.0e-2;       ///< m/s^2/sqrt(Hz)
  double gyro_bias_walk = 2.0e-5;    ///< rad/s^2/sqrt(Hz)
  double accel_bias_walk = 3.0e-4;   ///< m/s^3/sqrt(Hz)
  Eigen::Vector3d gyro_bias = Eigen::Vector3d(0.002, -0.0015, 0.001);
  Eigen::Vector3d accel_bias = Eigen::Vector3d(0.03, -0.02, 0.025);
};
template <class V>
void fields(V& v, ImuSimConfig& c) {
  v("rate_hz", c.rate_hz, "IMU rate");
  v("gyro_noise", c.gyro_noise, "gyro white noise density (rad/s/sqrt(Hz))");
  v("accel_noise", c.accel_noise, "accelerometer white noise density (m/s^2/sqrt(Hz))");
  v("gyro_bias_walk", c.gyro_bias_walk, "gyro bias random walk (rad/s^2/sqrt(Hz))");
  v("accel_bias_walk", c.accel_bias_walk, "accelerometer bias random walk (m/s^3/sqrt(Hz))");
  v("gyro_bias", c.gyro_bias, "initial gyro bias (rad/s)");
  v("accel_bias", c.accel_bias, "initial accelerometer bias (m/s^2)");
}

struct LidarSimConfig {
  LidarKind kind = LidarKind::kSpinning;
  double rate_hz = 10.0;
  int beams = 32;                    ///< spinning: rings
  int columns = 1024;                ///< spinning: columns per revolution
  double vfov_deg = 45.0;            ///< spinning: vertical field of view (symmetric)
  int livox_points = 24000;          ///< livox: points per scan
  int livox_lines = 6;               ///< livox: laser lines
  double livox_hfov_deg = 70.4;
  double livox_vfov_deg = 77.2;
  double min_range_m = 0.3;
  double max_range_m = 120.0;        ///< for a white target at normal incidence
  double range_noise_m = 0.01;       ///< sigma
  double dropout = 0.01;             ///< random return loss probability
  double blocked_deg = 0.0;          ///< spinning: sector behind the sensor (centred on -x) with no returns
  Eigen::Matrix4d T_imu_lidar = Eigen::Matrix4d::Identity();
};
template <class V>
void fields(V& v, LidarSimConfig& c) {
  v("kind", c.kind, "spinning (Ouster-like PointCloud2) or livox (Avia-like CustomMsg)");
  v("rate_hz", c.rate_hz, "scan rate");
  v("beams", c.beams, "spinning: number of beams (rings)");
  v("columns", c.columns, "spinning: columns per revolution");
  v("vfov_deg", c.vfov_deg, "spinning: vertical field of view (deg, symmetric)");
  v("livox_points", c.livox_points, "livox: points per scan");
  v("livox_lines", c.livox_lines, "livox: laser lines");
  v("livox_hfov_deg", c.livox_hfov_deg, "livox: horizontal field of view (deg)");
  v("livox_vfov_deg", c.livox_vfov_deg, "livox: vertical field of view (deg)");
  v("min_range_m", c.min_range_m, "minimum range (m)");
  v("max_range_m", c.max_range_m, "maximum range for a white target at normal incidence (m); "
                                  "darker / oblique surfaces reach less (sqrt of reflectivity*cos)");
  v("range_noise_m", c.range_noise_m, "range noise sigma (m)");
  v("dropout", c.dropout, "probability of losing a return at random");
  v("blocked_deg", c.blocked_deg, "spinning: width (deg) of the sector behind the sensor (centred on the LiDAR's -x, "
                                  "where a sweep starts and ends) blocked by the carrier: no returns there");
  v("T_imu_lidar", c.T_imu_lidar, "extrinsics: LiDAR frame to IMU frame");
}

struct CameraSimConfig {
  bool enabled = true;
  hylivo::CameraModel model = hylivo::CameraModel::kPinholeRadtan;
  int width = 640;
  int height = 480;
  double fx = 400.0, fy = 400.0, cx = 319.5, cy = 239.5;
  std::vector<double> distortion = {-0.06, 0.012, 4e-4, -3e-4};
  PixelEncoding encoding = PixelEncoding::kMono8;
  bool compressed = false;           ///< CompressedImage (png) instead of raw Image
  double rate_hz = 20.0;
  double offset_s = 0.0137;          ///< phase of the first image relative to the first LiDAR scan
  Eigen::Matrix4d T_cam_lidar = Eigen::Matrix4d::Identity();
  double exposure_s = 0.008;         ///< (initial) exposure time
  double gain = 1.0;                 ///< (initial) analogue gain
  bool auto_exposure = true;
  double ae_target = 0.4;            ///< target mean of the linear signal
  double ae_rate = 0.5;              ///< fraction of the log-error corrected per frame
  double min_exposure_s = 5e-5;
  double max_exposure_s = 0.02;
  double max_gain = 16.0;
  double full_well_e = 9000.0;       ///< electrons at saturation
  double sensitivity_e = 1.2e6;      ///< electrons per second per unit radiance
  double read_noise_e = 6.0;         ///< read noise sigma (electrons)
  double vignetting = 0.35;          ///< brightness loss at the image corner
  double response_gamma = 1.0;       ///< response curve out = in^gamma (1: linear)
  int max_subexposures = 5;          ///< motion blur: sub-exposures along the trajectory
  double blur_step_px = 1.5;         ///< image motion per sub-exposure
  std::vector<double> gain_steps;    ///< [t0, g0, t1, g1, ...]: gain g_i from time t_i on (fixed, no AE gain)
};
template <class V>
void fields(V& v, CameraSimConfig& c) {
  v("enabled", c.enabled, "simulate the camera");
  v("model", c.model, "pinhole_radtan or equidistant");
  v("width", c.width, "image width");
  v("height", c.height, "image height");
  v("fx", c.fx, "focal length x (px)");
  v("fy", c.fy, "focal length y (px)");
  v("cx", c.cx, "principal point x");
  v("cy", c.cy, "principal point y");
  v("distortion", c.distortion, "radtan: k1 k2 p1 p2 [k3]; equidistant: k1 k2 k3 k4");
  v("encoding", c.encoding, "mono8 or bgr8");
  v("compressed", c.compressed, "publish sensor_msgs/CompressedImage (png) instead of Image");
  v("rate_hz", c.rate_hz, "frame rate");
  v("offset_s", c.offset_s, "first image time relative to the first LiDAR scan (unsynchronised)");
  v("T_cam_lidar", c.T_cam_lidar, "extrinsics: LiDAR frame to camera frame");
  v("exposure_s", c.exposure_s, "(initial) exposure time (s)");
  v("gain", c.gain, "(initial) analogue gain");
  v("auto_exposure", c.auto_exposure, "adapt exposure and gain to the scene brightness");
  v("ae_target", c.ae_target, "auto exposure: target mean linear signal (0..1)");
  v("ae_rate", c.ae_rate, "auto exposure: fraction of the log error corrected per frame");
  v("min_exposure_s", c.min_exposure_s, "shortest exposure (s)");
  v("max_exposure_s", c.max_exposure_s, "longest exposure (s)");
  v("max_gain", c.max_gain, "largest analogue gain");
  v("full_well_e", c.full_well_e, "full-well capacity (electrons)");
  v("sensitivity_e", c.sensitivity_e, "electrons per second per unit radiance");
  v("read_noise_e", c.read_noise_e, "read noise sigma (electrons)");
  v("vignetting", c.vignetting, "relative brightness loss at the image corners");
  v("response_gamma", c.response_gamma, "camera response curve exponent (1 linear)");
  v("max_subexposures", c.max_subexposures, "motion blur: most sub-exposures per image");
  v("blur_step_px", c.blur_step_px, "motion blur: image motion (px) per sub-exposure");
  v("gain_steps", c.gain_steps, "scheduled analogue gain: [t0, g0, t1, g1, ...], gain g_i from t_i (s) on");
}

/// A light fixed in the world; `toggle_s` lists the times it switches on/off.
struct PointLight {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double intensity = 10.0;  ///< irradiance at 1 m (inverse-square falloff)
  bool on = true;           ///< state at t = 0
  std::vector<double> toggle_s;
};
template <class V>
void fields(V& v, PointLight& c) {
  v("position", c.position, "world position (m)");
  v("intensity", c.intensity, "irradiance at 1 m");
  v("on", c.on, "on at the start");
  v("toggle_s", c.toggle_s, "times (s) at which the light switches");
}

struct IlluminationConfig {
  double ambient = 1.0;             ///< diffuse ambient irradiance
  double sky = 1.5;                 ///< radiance of rays that leave the world
  double sun = 0.0;                 ///< directional irradiance
  double sun_azimuth_deg = 135.0;
  double sun_elevation_deg = 45.0;
  bool sun_shadows = false;         ///< shadow rays for the sun
  double headlamp = 0.0;            ///< headlamp irradiance at 1 m on its axis
  double headlamp_cone_deg = 35.0;  ///< half angle
  std::vector<PointLight> lights;
  double light_switch_s = 0.0;      ///< duration of a world light's switch (linear ramp; 0: instant)
  double ramp = 0.0;                ///< severity of a global sunset-like ramp (0 off, 1: to 5%)
  double ramp_start_s = 0.0, ramp_end_s = 0.0;
  double switches = 0.0;            ///< severity of sudden global switches (1: 90% darker)
  std::vector<double> switch_s;     ///< times of the sudden switches (alternating dark / bright)
  double low_light = 0.0;           ///< severity of a low-light section (1: 1% of the light)
  double low_light_start_s = 0.0, low_light_end_s = 0.0;
  double low_light_edge_s = 1.0;    ///< fade in/out of the low-light section
  double overexposure = 0.0;        ///< severity of over-bright bursts (1: 8x brighter)
  std::vector<double> overexposure_s;  ///< start, end pairs (s)
  double clouds = 0.0;              ///< severity of moving cloud shadows on the sun (1: 85% blocked)
  double cloud_scale_m = 120.0;
  double wind_mps = 5.0;
};
template <class V>
void fields(V& v, IlluminationConfig& c) {
  v("ambient", c.ambient, "diffuse ambient irradiance");
  v("sky", c.sky, "radiance of rays leaving the world");
  v("sun", c.sun, "directional sun irradiance");
  v("sun_azimuth_deg", c.sun_azimuth_deg, "sun azimuth (deg from +x towards +y)");
  v("sun_elevation_deg", c.sun_elevation_deg, "sun elevation (deg)");
  v("sun_shadows", c.sun_shadows, "cast shadow rays towards the sun");
  v("headlamp", c.headlamp, "headlamp irradiance at 1 m (carried with the camera)");
  v("headlamp_cone_deg", c.headlamp_cone_deg, "headlamp cone half angle (deg)");
  v("lights", c.lights, "lights fixed in the world");
  v("light_switch_s", c.light_switch_s, "duration of a world light's switch on/off (s, linear ramp)");
  v("ramp", c.ramp, "severity of a global brightness ramp (0 off, 1 down to 5%)");
  v("ramp_start_s", c.ramp_start_s, "ramp start (s)");
  v("ramp_end_s", c.ramp_end_s, "ramp end (s)");
  v("switches", c.switches, "severity of sudden global switches (1: 90% darker)");
  v("switch_s", c.switch_s, "switch times (s), alternately dark and bright");
  v("low_light", c.low_light, "severity of the low-light section (1: 1% of the light)");
  v("low_light_start_s", c.low_light_start_s, "low-light start (s)");
  v("low_light_end_s", c.low_light_end_s, "low-light end (s)");
  v("low_light_edge_s", c.low_light_edge_s, "low-light fade in/out time (s)");
  v("overexposure", c.overexposure, "severity of over-bright bursts (1: 8x)");
  v("overexposure_s", c.overexposure_s, "burst start/end pairs (s)");
  v("clouds", c.clouds, "severity of moving cloud shadows (1: 85% of the sun blocked)");
  v("cloud_scale_m", c.cloud_scale_m, "cloud size (m)");
  v("wind_mps", c.wind_mps, "cloud drift speed (m/s)");
}

/// The `corridor` scenario's lamps and layout (other scenarios ignore these keys).
struct CorridorConfig {
  std::vector<double> lamps_off_s = {8.0, 13.0, 26.0, 31.0, 34.5};  ///< the ceiling lamps switch off
  std::vector<double> lamps_dark_s = {2.5, 1.2, 1.5, 0.6, 2.3};     ///< ... and back on this much later
  double switch_factor = 6.5;     ///< mean image brightness, lamps on / lamps off (headlamp only)
  double low_light_gain = 16.0;   ///< camera gain in the low-light section (illumination.low_light_*)
  double lamp_spacing_m = 4.0;
  double width_m = 3.0;
  double height_m = 3.0;
  double end_clearance_m = 58.0;  ///< end walls at least this far from the path (beyond the LiDAR's reach)
};
template <class V>
void fields(V& v, CorridorConfig& c) {
  v("lamps_off_s", c.lamps_off_s, "corridor: times (s) the ceiling lamps switch off");
  v("lamps_dark_s", c.lamps_dark_s, "corridor: how long (s) each switch-off lasts");
  v("switch_factor", c.switch_factor, "corridor: image brightness lamps on / off (the headlamp stays on)");
  v("low_light_gain", c.low_light_gain, "corridor: camera gain during illumination.low_light_start_s..end_s");
  v("lamp_spacing_m", c.lamp_spacing_m, "corridor: distance between ceiling lamps (m)");
  v("width_m", c.width_m, "corridor: width (m)");
  v("height_m", c.height_m, "corridor: height (m)");
  v("end_clearance_m", c.end_clearance_m, "corridor: end walls at least this far from the path (m)");
}

struct SimConfig {
  std::string scenario = "steady";
  std::uint64_t seed = 1;
  double duration_s = 60.0;
  io::Compression compression = io::Compression::kLz4;  ///< bag chunk compression
  TopicsConfig topics;
  MotionConfig motion;
  ImuSimConfig imu;
  LidarSimConfig lidar;
  CameraSimConfig camera;
  IlluminationConfig illumination;
  CorridorConfig corridor;
};
template <class V>
void fields(V& v, SimConfig& c) {
  v("scenario", c.scenario, "steady, quad, cave, valley, corridor, corridor_shake, hall or tunnel");
  v("seed", c.seed, "random seed (textures, noise)");
  v("duration_s", c.duration_s, "sequence length (s)");
  v("compression", c.compression, "bag compression: none, lz4 or bz2");
  v("topics", c.topics, "");
  v("motion", c.motion, "");
  v("imu", c.imu, "");
  v("lidar", c.lidar, "");
  v("camera", c.camera, "");
  v("illumination", c.illumination, "");
  v("corridor", c.corridor, "");
}

}  // namespace hylivo::sim
