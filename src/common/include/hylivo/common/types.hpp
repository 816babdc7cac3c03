#pragma once
// Plain sensor structs shared by every module. Conventions (docs/conventions.md):
//  - time is int64 nanoseconds (TimeNs) everywhere inside hylivo;
//  - T_a_b maps points from frame b to frame a (p_a = T_a_b * p_b).
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

namespace hylivo {

using TimeNs = std::int64_t;

constexpr TimeNs kNsPerSec = 1'000'000'000;
constexpr double to_seconds(TimeNs t) { return static_cast<double>(t) * 1e-9; }
constexpr TimeNs from_seconds(double s) { return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)); }

/// One IMU sample in the IMU frame; accelerations already in m/s^2.
struct ImuSample {
  TimeNs stamp = 0;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< rad/s
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< m/s^2 (specific force)
};

/// One LiDAR return in the LiDAR frame.
struct LidarPoint {
  float x = 0.F, y = 0.F, z = 0.F;
  float intensity = 0.F;
  std::int32_t offset_ns = 0;  ///< time of the return relative to LidarScan::stamp
  std::uint16_t ring = 0;      ///< beam/line index (0 when unknown)
};

/// One LiDAR sweep (or a part of one). stamp = time of the earliest return's
/// reference (scan start); each point's time is stamp + offset_ns.
struct LidarScan {
  TimeNs stamp = 0;
  std::vector<LidarPoint> points;
};

/// One camera image. `image` is CV_8UC1 (mono) or CV_8UC3 (BGR); mono16 is
/// converted to 8 bit by the decoder.
struct ImageFrame {
  TimeNs stamp = 0;
  cv::Mat image;
};

/// A timestamped pose T_world_body.
struct StampedPose {
  TimeNs stamp = 0;
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
};

}  // namespace hylivo
