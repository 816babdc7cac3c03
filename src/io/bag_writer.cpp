#include <hylivo/io/bag_writer.hpp>

#include <rosbag/bag.h>

#include <hylivo/common/error.hpp>

#include "raw_message.hpp"

namespace hylivo::io {

struct BagWriter::Impl {
  rosbag::Bag bag;
};

namespace {
constexpr double kStandardGravity = 9.80665;

rosbag::compression::CompressionType to_rosbag(Compression c) {
  switch (c) {
    case Compression::kBz2: return rosbag::compression::BZ2;
    case Compression::kLz4: return rosbag::compression::LZ4;
    case Compression::kNone: break;
  }
  return rosbag::compression::Uncompressed;
}

ros::Time to_ros_time(TimeNs t) {
  ros::Time out;
  out.fromNSec(static_cast<std::uint64_t>(t));
  return out;
}
}  // namespace

BagWriter::BagWriter(const std::filesystem::path& path, Compression compression, std::uint32_t chunk_threshold_bytes)
    : impl_(std::make_unique<Impl>()), path_(path) {
  try {
    impl_->bag.open(path.string(), rosbag::bagmode::Write);
    impl_->bag.setCompression(to_rosbag(compression));
    impl_->bag.setChunkThreshold(chunk_threshold_bytes);
  } catch (const rosbag::BagException& e) {
    fail(ErrorCode::kIo, "cannot create bag '{}': {}; check the folder exists and is writable", path.string(), e.what());
  }
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() explicitly to see errors
  }
}

void BagWriter::close() {
  if (!impl_ || !impl_->bag.isOpen()) return;
  try {
    impl_->bag.close();
  } catch (const rosbag::BagException& e) {
    fail(ErrorCode::kIo, "closing bag '{}' failed: {}", path_.string(), e.what());
  }
}

void BagWriter::write_raw(const std::string& topic, TimeNs stamp, const MessageType& type,
                          std::span<const std::uint8_t> bytes) {
  write_raw(topic, stamp, type.datatype, type.md5, type.definition, bytes);
}

void BagWriter::write_raw(const std::string& topic, TimeNs stamp, const std::string& datatype, const std::string& md5,
                          const std::string& definition, std::span<const std::uint8_t> bytes) {
  if (!impl_->bag.isOpen()) fail(ErrorCode::kInternal, "BagWriter: write to '{}' after close()", path_.string());
  if (stamp <= 0) fail(ErrorCode::kBadData, "BagWriter: message time {} ns on '{}' must be positive", stamp, topic);
  detail::RawMessage msg{&datatype, &md5, &definition, bytes.data(), static_cast<std::uint32_t>(bytes.size())};
  try {
    impl_->bag.write(topic, to_ros_time(stamp), msg);
  } catch (const rosbag::BagException& e) {
    fail(ErrorCode::kIo, "writing '{}' to bag '{}' failed: {}", topic, path_.string(), e.what());
  }
  ++count_;
}

RosHeader BagWriter::next_header(const std::string& topic, TimeNs stamp, const std::string& frame_id) {
  return RosHeader{seq_[topic]++, stamp, frame_id};
}

void BagWriter::write_imu(const std::string& topic, const ImuSample& sample, const std::string& frame_id,
                          bool accel_in_g) {
  const Bytes b = serialize_imu(next_header(topic, sample.stamp, frame_id), sample,
                                accel_in_g ? 1.0 / kStandardGravity : 1.0);
  write_raw(topic, sample.stamp, msg::kImu, b);
}

void BagWriter::write_pointcloud2(const std::string& topic, TimeNs stamp, std::span<const LidarPoint> points,
                                  const std::string& frame_id, const CloudLayout& layout) {
  write_raw(topic, stamp, msg::kPointCloud2, serialize_pointcloud2(next_header(topic, stamp, frame_id), points, layout));
}

void BagWriter::write_livox_custom(const std::string& topic, TimeNs stamp, std::span<const LidarPoint> points,
                                   bool driver2, const std::string& frame_id) {
  write_raw(topic, stamp, driver2 ? msg::kLivox2Custom : msg::kLivoxCustom,
            serialize_livox_custom(next_header(topic, stamp, frame_id), points));
}

void BagWriter::write_image(const std::string& topic, TimeNs stamp, const cv::Mat& image, const std::string& frame_id,
                            const std::string& encoding) {
  write_raw(topic, stamp, msg::kImage, serialize_image(next_header(topic, stamp, frame_id), image, encoding));
}

void BagWriter::write_compressed_image(const std::string& topic, TimeNs stamp, const cv::Mat& image,
                                       const std::string& format, const std::string& frame_id) {
  write_raw(topic, stamp, msg::kCompressedImage,
            serialize_compressed_image(next_header(topic, stamp, frame_id), image, format));
}

void BagWriter::write_navsatfix(const std::string& topic, TimeNs stamp, const NavSatFixData& fix,
                                const std::string& frame_id) {
  write_raw(topic, stamp, msg::kNavSatFix, serialize_navsatfix(next_header(topic, stamp, frame_id), fix));
}

void BagWriter::write_velodyne_scan(const std::string& topic, TimeNs stamp, std::span<const VelodynePacket> packets,
                                    const std::string& frame_id) {
  write_raw(topic, stamp, msg::kVelodyneScan,
            serialize_velodyne_scan(next_header(topic, stamp, frame_id), packets));
}

}  // namespace hylivo::io
