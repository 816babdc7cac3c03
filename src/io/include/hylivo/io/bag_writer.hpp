#pragma once
// Writes ROS1 bags (v2.0) through Debian's rosbag_storage with the real
// datatype, md5 and full definition of every message type, so that Debian's
// ROS1 bag tools (`rosbag info`, python `rosbag`) and hylivo read them alike.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <utility>

#include <opencv2/core/mat.hpp>

#include <hylivo/common/types.hpp>
#include <hylivo/io/message_types.hpp>
#include <hylivo/io/ros_serialize.hpp>

namespace hylivo::io {

enum class Compression { kNone, kBz2, kLz4 };
constexpr auto enum_names(Compression) {
  return std::array{std::pair{Compression::kNone, "none"}, std::pair{Compression::kBz2, "bz2"},
                    std::pair{Compression::kLz4, "lz4"}};
}

class BagWriter {
 public:
  /// Creates/overwrites `path` (throws kIo when it cannot be written).
  explicit BagWriter(const std::filesystem::path& path, Compression compression = Compression::kNone,
                     std::uint32_t chunk_threshold_bytes = 768 * 1024);
  ~BagWriter();  ///< closes the bag (writes the index)
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// Writes a serialized message with receive time `stamp` (throws kIo).
  void write_raw(const std::string& topic, TimeNs stamp, const MessageType& type, std::span<const std::uint8_t> bytes);
  void write_raw(const std::string& topic, TimeNs stamp, const std::string& datatype, const std::string& md5,
                 const std::string& definition, std::span<const std::uint8_t> bytes);

  /// sensor_msgs/Imu; accelerations are divided by 9.80665 when `accel_in_g`.
  void write_imu(const std::string& topic, const ImuSample& sample, const std::string& frame_id = "imu",
                 bool accel_in_g = false);
  /// sensor_msgs/PointCloud2 in the given layout (default: Ouster x,y,z,intensity,t uint32 ns,ring uint16).
  void write_pointcloud2(const std::string& topic, TimeNs stamp, std::span<const LidarPoint> points,
                         const std::string& frame_id = "lidar", const CloudLayout& layout = ouster_layout());
  /// livox_ros_driver/CustomMsg (driver2: livox_ros_driver2/CustomMsg); stamp = timebase.
  void write_livox_custom(const std::string& topic, TimeNs stamp, std::span<const LidarPoint> points,
                          bool driver2 = false, const std::string& frame_id = "livox_frame");
  /// sensor_msgs/Image (mono8 / bgr8 from the Mat type unless `encoding` is given).
  void write_image(const std::string& topic, TimeNs stamp, const cv::Mat& image, const std::string& frame_id = "camera",
                   const std::string& encoding = "");
  /// sensor_msgs/CompressedImage, format "jpeg" or "png".
  void write_compressed_image(const std::string& topic, TimeNs stamp, const cv::Mat& image,
                              const std::string& format = "jpeg", const std::string& frame_id = "camera");
  void write_navsatfix(const std::string& topic, TimeNs stamp, const NavSatFixData& fix,
                       const std::string& frame_id = "gps");
  void write_velodyne_scan(const std::string& topic, TimeNs stamp, std::span<const VelodynePacket> packets,
                           const std::string& frame_id = "velodyne");

  /// Finishes the bag (idempotent; the destructor calls it).
  void close();
  [[nodiscard]] std::size_t message_count() const { return count_; }

 private:
  RosHeader next_header(const std::string& topic, TimeNs stamp, const std::string& frame_id);

  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path path_;
  std::map<std::string, std::uint32_t> seq_;
  std::size_t count_ = 0;
};

}  // namespace hylivo::io
