#pragma once
// ROS1 serialization of the messages hylivo writes (little-endian wire format),
// from plain structs. Used by BagWriter (the simulator's bags, test bags) and by
// decoder tests and benchmarks.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include <hylivo/common/types.hpp>

namespace hylivo::io {

using Bytes = std::vector<std::uint8_t>;

/// std_msgs/Header contents.
struct RosHeader {
  std::uint32_t seq = 0;
  TimeNs stamp = 0;
  std::string frame_id;
};

/// sensor_msgs/PointField datatypes.
enum class PointDatatype : std::uint8_t {
  kInt8 = 1, kUint8 = 2, kInt16 = 3, kUint16 = 4, kInt32 = 5, kUint32 = 6, kFloat32 = 7, kFloat64 = 8
};
/// Which LidarPoint value a PointCloud2 field carries when writing.
enum class PointAttribute { kX, kY, kZ, kIntensity, kTime, kRing, kPadding };

struct CloudField {
  std::string name;
  PointDatatype datatype = PointDatatype::kFloat32;
  PointAttribute attribute = PointAttribute::kPadding;
};

/// How LidarPoints are laid out in a PointCloud2 (fields packed in order).
struct CloudLayout {
  std::vector<CloudField> fields;
  double time_per_ns = 1.0;     ///< time field value = offset_ns * time_per_ns (+ stamp when absolute)
  bool absolute_time = false;   ///< time field = absolute time (stamp + offset) instead of the offset
  std::uint32_t height = 1;     ///< rows (organised clouds: width = points / height)
  bool dense = true;
};
/// Ouster driver layout: x y z (f32) pad, intensity f32, t uint32 ns, reflectivity u16, ring u16 (ring_uint8: uint8).
CloudLayout ouster_layout(bool ring_uint8 = false);
/// Velodyne driver: x y z intensity (f32), ring u16, time f32 seconds relative.
CloudLayout velodyne_layout();
/// Hesai driver: x y z intensity (f32), timestamp f64 absolute seconds, ring u16.
CloudLayout hesai_layout();
/// Livox driver as PointCloud2: x y z intensity (f32), tag u8, line u8, offset_time u32 ns... (timestamp f64 absent).
CloudLayout livox_pointcloud2_layout();

Bytes serialize_imu(const RosHeader& header, const ImuSample& sample, double accel_scale = 1.0);
Bytes serialize_pointcloud2(const RosHeader& header, std::span<const LidarPoint> points, const CloudLayout& layout);
/// Livox CustomMsg (livox_ros_driver and driver2 share the layout): header.stamp = timebase.
Bytes serialize_livox_custom(const RosHeader& header, std::span<const LidarPoint> points, std::uint8_t lidar_id = 0);
/// sensor_msgs/Image; encoding "" picks mono8 / bgr8 / bgra8 / mono16 from the Mat type.
Bytes serialize_image(const RosHeader& header, const cv::Mat& image, const std::string& encoding = "");
/// sensor_msgs/CompressedImage, format "jpeg" or "png" (throws kUnsupported otherwise).
Bytes serialize_compressed_image(const RosHeader& header, const cv::Mat& image, const std::string& format,
                                 int jpeg_quality = 95);
struct NavSatFixData {
  std::int8_t status = 0;  ///< -1 no fix, 0 fix, 1 SBAS, 2 GBAS (RTK)
  std::uint16_t service = 1;
  double latitude_deg = 0, longitude_deg = 0, altitude_m = 0;
};
Bytes serialize_navsatfix(const RosHeader& header, const NavSatFixData& fix);

/// One raw VLP-16 UDP packet payload (velodyne_msgs/VelodynePacket).
struct VelodynePacket {
  TimeNs stamp = 0;
  std::array<std::uint8_t, 1206> data{};
};
/// One VLP-16 data block: azimuth (0.01 deg) and 2 x 16 returns (distance in
/// 2 mm units, intensity) for the two firing sequences.
struct Vlp16Block {
  std::uint16_t azimuth_centideg = 0;
  std::array<std::uint16_t, 32> distance_2mm{};
  std::array<std::uint8_t, 32> intensity{};
};
/// Packs 12 blocks, the sensor's microsecond timestamp and the factory bytes
/// (0x37 strongest return, 0x22 VLP-16) into a packet.
VelodynePacket make_vlp16_packet(TimeNs stamp, const std::array<Vlp16Block, 12>& blocks, std::uint32_t timestamp_us);
Bytes serialize_velodyne_scan(const RosHeader& header, std::span<const VelodynePacket> packets);

}  // namespace hylivo::io
