#pragma once
// Sensor set-up: topics, calibration, noise. Lives apart from algorithm tuning
// (YAML section `sensors:`). Each struct lists its fields once in `fields()`,
// which the config reader/writer (hylivo/config/fields.hpp) visits.
#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace hylivo {

enum class AccelUnit { kMetersPerSecond2, kG };
constexpr auto enum_names(AccelUnit) {
  return std::array{std::pair{AccelUnit::kMetersPerSecond2, "m/s2"}, std::pair{AccelUnit::kG, "g"}};
}

enum class CameraModel { kPinholeRadtan, kEquidistant };
constexpr auto enum_names(CameraModel) {
  return std::array{std::pair{CameraModel::kPinholeRadtan, "pinhole_radtan"},
                    std::pair{CameraModel::kEquidistant, "equidistant"}};
}

/// How the per-point time field of a PointCloud2 is interpreted.
enum class PointTimeUnit { kAuto, kSeconds, kMilliseconds, kMicroseconds, kNanoseconds };
constexpr auto enum_names(PointTimeUnit) {
  return std::array{std::pair{PointTimeUnit::kAuto, "auto"}, std::pair{PointTimeUnit::kSeconds, "s"},
                    std::pair{PointTimeUnit::kMilliseconds, "ms"},
                    std::pair{PointTimeUnit::kMicroseconds, "us"},
                    std::pair{PointTimeUnit::kNanoseconds, "ns"}};
}
enum class PointTimeReference { kAuto, kRelative, kAbsolute };
constexpr auto enum_names(PointTimeReference) {
  return std::array{std::pair{PointTimeReference::kAuto, "auto"},
                    std::pair{PointTimeReference::kRelative, "relative"},
                    std::pair{PointTimeReference::kAbsolute, "absolute"}};
}

struct TopicsConfig {
  std::string imu = "/imu";
  std::string lidar = "/lidar";
  std::string camera = "/camera";  ///< empty: no camera (LIO only)
};
template <class V>
void fields(V& v, TopicsConfig& c) {
  v("imu", c.imu, "IMU topic (sensor_msgs/Imu)");
  v("lidar", c.lidar, "LiDAR topic (PointCloud2, livox CustomMsg or velodyne_msgs/VelodyneScan)");
  v("camera", c.camera, "camera topic (Image or CompressedImage); empty for none");
}

struct ImuCalibration {
  AccelUnit accel_unit = AccelUnit::kMetersPerSecond2;
  double gyro_noise = 0.01;         ///< continuous-time white noise, rad/s/sqrt(Hz) (FAST-LIVO2 'gyr_cov')
  double accel_noise = 0.1;         ///< m/s^2/sqrt(Hz) ('acc_cov')
  double gyro_bias_noise = 1e-4;    ///< bias random walk ('b_gyr_cov')
  double accel_bias_noise = 1e-4;   ///< ('b_acc_cov')
  double time_offset_s = 0.0;       ///< added to IMU stamps
};
template <class V>
void fields(V& v, ImuCalibration& c) {
  v("accel_unit", c.accel_unit, "unit of linear_acceleration: m/s2 or g");
  v("gyro_noise", c.gyro_noise, "gyro white noise");
  v("accel_noise", c.accel_noise, "accelerometer white noise");
  v("gyro_bias_noise", c.gyro_bias_noise, "gyro bias random walk");
  v("accel_bias_noise", c.accel_bias_noise, "accelerometer bias random walk");
  v("time_offset_s", c.time_offset_s, "added to IMU stamps");
}

struct LidarCalibration {
  Eigen::Matrix4d T_imu_lidar = Eigen::Matrix4d::Identity();
  double time_offset_s = 0.0;          ///< added to LiDAR stamps
  std::string time_field = "auto";     ///< PointCloud2 per-point time field name ("auto": t/time/timestamp/offset_time)
  PointTimeUnit time_unit = PointTimeUnit::kAuto;
  PointTimeReference time_reference = PointTimeReference::kAuto;
  double range_noise = 0.02;           ///< m (per-point covariance)
  double bearing_noise_deg = 0.05;     ///< deg
  int velodyne_scan_columns = 0;       ///< VelodyneScan: 0 = whole message is one scan
};
template <class V>
void fields(V& v, LidarCalibration& c) {
  v("T_imu_lidar", c.T_imu_lidar, "4x4 transform mapping LiDAR points into the IMU frame");
  v("time_offset_s", c.time_offset_s, "added to LiDAR stamps");
  v("time_field", c.time_field, "per-point time field (auto: t, time, timestamp, offset_time)");
  v("time_unit", c.time_unit, "unit of the per-point time field: auto, s, ms, us, ns");
  v("time_reference", c.time_reference, "per-point time is relative to the scan stamp or absolute");
  v("range_noise", c.range_noise, "range noise sigma in m");
  v("bearing_noise_deg", c.bearing_noise_deg, "bearing noise sigma in degrees");
}

struct CameraCalibration {
  CameraModel model = CameraModel::kPinholeRadtan;
  int width = 640;
  int height = 480;
  double fx = 400.0, fy = 400.0, cx = 320.0, cy = 240.0;
  std::vector<double> distortion;  ///< radtan: k1 k2 p1 p2 [k3]; equidistant: k1..k4
  double scale = 1.0;              ///< images (and intrinsics) are resized by this factor before use
  Eigen::Matrix4d T_cam_lidar = Eigen::Matrix4d::Identity();
  double time_offset_s = 0.0;      ///< added to image stamps
  double initial_exposure_s = 0.01;
  /// Radial vignetting V = 1 + k1 r² + k2 r⁴ + k3 r⁶ (r = 1 at pixel (0, 0)), divided out
  /// of the images before the photometric update; empty: none (FAST-LIVO2).
  std::vector<double> vignetting;
};
template <class V>
void fields(V& v, CameraCalibration& c) {
  v("model", c.model, "pinhole_radtan or equidistant");
  v("width", c.width, "image width in pixels (before scaling)");
  v("height", c.height, "image height in pixels (before scaling)");
  v("fx", c.fx, "focal length x (pixels)");
  v("fy", c.fy, "focal length y (pixels)");
  v("cx", c.cx, "principal point x");
  v("cy", c.cy, "principal point y");
  v("distortion", c.distortion, "radtan: k1 k2 p1 p2 [k3]; equidistant: k1 k2 k3 k4");
  v("scale", c.scale, "resize factor applied to images before use (e.g. 0.25 for 2448x2048)");
  v("T_cam_lidar", c.T_cam_lidar, "4x4 transform mapping LiDAR points into the camera frame");
  v("time_offset_s", c.time_offset_s, "added to image stamps");
  v("initial_exposure_s", c.initial_exposure_s, "initial exposure time (sets the inverse-exposure state)");
  v("vignetting", c.vignetting,
    "photometric calibration: brightness V = 1 + k1 r^2 + k2 r^4 + k3 r^6 relative to the principal point "
    "(r: distance to it over its distance to pixel (0, 0)), divided out before the sparse-direct update; [] none");
}

struct SensorConfig {
  TopicsConfig topics;
  ImuCalibration imu;
  LidarCalibration lidar;
  CameraCalibration camera;
};
template <class V>
void fields(V& v, SensorConfig& c) {
  v("topics", c.topics, "");
  v("imu", c.imu, "");
  v("lidar", c.lidar, "");
  v("camera", c.camera, "");
}

}  // namespace hylivo
