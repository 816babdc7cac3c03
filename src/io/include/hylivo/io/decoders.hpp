#pragma once
// Decoders from serialized ROS1 messages (raw bytes as stored in a bag) into
// hylivo's plain structs. Every read is bounds-checked: malformed bytes give
// hylivo::Error (kBadData: truncated/malformed; kUnsupported: encoding, field
// layout), never an out-of-range read. Output structs are reused (no
// allocation when sizes repeat).
#include <cstdint>
#include <span>
#include <string>

#include <hylivo/common/calibration.hpp>
#include <hylivo/common/types.hpp>

namespace hylivo::io {

/// Points dropped while decoding one scan.
struct DecodeStats {
  std::size_t nonfinite = 0;  ///< NaN/Inf coordinates
  std::size_t no_return = 0;  ///< (0, 0, 0) or zero range (organised clouds, empty VLP-16 returns)
  void clear() { *this = {}; }
};

/// sensor_msgs/Imu; linear_acceleration is multiplied by `accel_scale`
/// (9.80665 for IMUs that report g). Throws kBadData on NaN/Inf.
void decode_imu(std::span<const std::uint8_t> bytes, double accel_scale, ImuSample& out);

/// sensor_msgs/PointCloud2 by field name and datatype (see LidarCalibration
/// for the per-point time field). stamp = header stamp, moved to the earliest
/// point when per-point times are negative.
void decode_pointcloud2(std::span<const std::uint8_t> bytes, const LidarCalibration& calib, LidarScan& out,
                        DecodeStats& stats);

/// livox_ros_driver/CustomMsg and livox_ros_driver2/CustomMsg: stamp = header
/// stamp, per-point offset_time (ns from timebase), reflectivity, line.
void decode_livox_custom(std::span<const std::uint8_t> bytes, LidarScan& out, DecodeStats& stats);

/// velodyne_msgs/VelodyneScan with VLP-16 packets (strongest or last return):
/// per-point firing time (packet stamp + firing offset), azimuth interpolated
/// within a block; stamp = header stamp (moved to the earliest firing if earlier).
void decode_velodyne_scan(std::span<const std::uint8_t> bytes, LidarScan& out, DecodeStats& stats);

/// sensor_msgs/Image: mono8, mono16 (-> 8 bit), bgr8, rgb8, bgra8, rgba8 -> CV_8UC1 / CV_8UC3 BGR.
void decode_image(std::span<const std::uint8_t> bytes, ImageFrame& out);
/// sensor_msgs/CompressedImage (JPEG or PNG) -> CV_8UC1 / CV_8UC3 BGR.
void decode_compressed_image(std::span<const std::uint8_t> bytes, ImageFrame& out);

struct NavSatFix {
  TimeNs stamp = 0;
  std::int8_t status = -1;  ///< -1 no fix, 0 fix, 1 SBAS, 2 GBAS (RTK)
  double latitude_deg = 0, longitude_deg = 0, altitude_m = 0;
};
void decode_navsatfix(std::span<const std::uint8_t> bytes, NavSatFix& out);

/// Header stamp of any message that starts with std_msgs/Header.
TimeNs decode_header_stamp(std::span<const std::uint8_t> bytes);

}  // namespace hylivo::io
