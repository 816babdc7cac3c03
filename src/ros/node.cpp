#include <hylivo/ros/node.hpp>

#include <cstring>
#include <optional>
#include <sstream>

#include <chrono>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>
#include <hylivo/io/decoders.hpp>
#include <hylivo/io/stream_checks.hpp>
#include <hylivo/pipeline/odometry.hpp>

#include "ros_sink.hpp"
#include "ros_transport.hpp"

namespace hylivo::ros1 {

namespace {

/// One subscribed sensor topic: decodes the raw bytes with hylivo's decoders,
/// checks order and sequence, counts.
class Input {
 public:
  Input(std::string topic, io::SensorRole role, const SensorConfig& sensors, TopicCounts& counts,
        NodeReport& report)
      : topic_(std::move(topic)), role_(role), sensors_(sensors), counts_(counts), report_(report) {}

  /// The decoded message, or nothing when it is skipped (late, malformed: counted and logged).
  std::optional<io::SensorMessage> decode(const std::string& datatype, std::span<const std::uint8_t> bytes) {
    ++counts_.received;
    check_sequence(bytes);
    try {
      io::SensorMessage out = convert(datatype, bytes);
      const TimeNs stamp = std::visit([](const auto& v) { return v.stamp; }, out);
      if (last_ != 0 && stamp <= last_) {
        ++counts_.late;
        warn(fmt::format("late or repeated message on '{}' at {:.6f} s (previous {:.6f} s) skipped", topic_,
                         to_seconds(stamp), to_seconds(last_)));
        return std::nullopt;
      }
      last_ = stamp;
      ++counts_.decoded;
      return out;
    } catch (const Error& e) {
      if (e.code() == ErrorCode::kUnsupported || e.code() == ErrorCode::kImageSize) throw;
      ++counts_.malformed;
      warn(fmt::format("bad message on '{}' skipped: {}", topic_, e.what()));
      return std::nullopt;
    }
  }

 private:
  io::SensorMessage convert(const std::string& datatype, std::span<const std::uint8_t> b) {
    const io::MessageKind kind = io::message_kind(datatype);
    if (role_ == io::SensorRole::kImu && kind == io::MessageKind::kImu) {
      ImuSample s;
      io::decode_imu(b, sensors_.imu.accel_unit == AccelUnit::kG ? 9.80665 : 1.0, s);
      s.stamp += from_seconds(sensors_.imu.time_offset_s);
      return s;
    }
    if (role_ == io::SensorRole::kLidar) {
      LidarScan scan;
      io::DecodeStats stats;
      if (kind == io::MessageKind::kPointCloud2) io::decode_pointcloud2(b, sensors_.lidar, scan, stats);
      else if (kind == io::MessageKind::kLivoxCustom) io::decode_livox_custom(b, scan, stats);
      else if (kind == io::MessageKind::kVelodyneScan) io::decode_velodyne_scan(b, scan, stats);
      else unsupported(datatype);
      if (scan.points.empty()) fail(ErrorCode::kBadData, "empty LiDAR scan");
      scan.stamp += from_seconds(sensors_.lidar.time_offset_s);
      return scan;
    }
    if (role_ == io::SensorRole::kCamera &&
        (kind == io::MessageKind::kImage || kind == io::MessageKind::kCompressedImage)) {
      ImageFrame f;
      if (kind == io::MessageKind::kImage) io::decode_image(b, f);
      else io::decode_compressed_image(b, f);
      if (f.image.cols != sensors_.camera.width || f.image.rows != sensors_.camera.height) {
        fail(ErrorCode::kImageSize, "image on '{}' is {}x{} but sensors.camera.width/height say {}x{}; fix the camera "
             "calibration or the camera topic", topic_, f.image.cols, f.image.rows, sensors_.camera.width,
             sensors_.camera.height);
      }
      f.stamp += from_seconds(sensors_.camera.time_offset_s);
      return f;
    }
    unsupported(datatype);
  }

  [[noreturn]] void unsupported(const std::string& datatype) const {
    fail(ErrorCode::kUnsupported, "topic '{}' carries {}, which hylivo cannot decode for this sensor; check "
         "sensors.topics in the config", topic_, datatype);
  }

  /// header.seq gaps: messages lost between the publisher and this node.
  void check_sequence(std::span<const std::uint8_t> bytes) {
    if (bytes.size() < 4) return;
    std::uint32_t seq = 0;
    std::memcpy(&seq, bytes.data(), 4);
    if (have_seq_ && seq > seq_ + 1) {
      counts_.missing += seq - seq_ - 1;
      warn(fmt::format("{} message(s) missing on '{}' (header.seq {} -> {})", seq - seq_ - 1, topic_, seq_, seq));
    }
    have_seq_ = true;
    seq_ = seq;
  }

  void warn(const std::string& w) {
    // Logged at most once a second (a burst of late messages is one line), all counted.
    const auto now = std::chrono::steady_clock::now();
    if (now - last_log_ > std::chrono::seconds(1)) {
      fmt::print(stderr, "hylivo ros: warning: {}\n", w);
      last_log_ = now;
    }
    if (report_.warnings.size() < 100) report_.warnings.push_back(w);
  }

  std::string topic_;
  io::SensorRole role_;
  const SensorConfig& sensors_;
  TopicCounts& counts_;
  NodeReport& report_;
  std::chrono::steady_clock::time_point last_log_{};
  TimeNs last_ = 0;
  std::uint32_t seq_ = 0;
  bool have_seq_ = false;
};

}  // namespace

void run_node(const pipeline::Config& config, const NodeOptions& options, pipeline::RunFolder& folder,
              NodeReport& report) {
  std::unique_ptr<RosTransport> transport;
  try {
    transport = std::make_unique<RosTransport>(options.node_name, options.ns, options.world_frame, options.body_frame);
  } catch (const std::runtime_error& e) {
    fail(ErrorCode::kUsage, "{}", e.what());
  }
  RosSink sink(*transport, options, folder);
  pipeline::Odometry odometry(config, sink);
  const bool camera = config.frontend != pipeline::Frontend::kLio && !config.sensors.topics.camera.empty();
  std::vector<std::unique_ptr<Input>> inputs;
  auto last_message = std::chrono::steady_clock::now();
  bool any = false;
  const auto subscribe = [&](const std::string& topic, io::SensorRole role) {
    inputs.push_back(std::make_unique<Input>(topic, role, config.sensors, report.topics[topic], report));
    Input* input = inputs.back().get();
    transport->subscribe(topic, options.queue_size,
                         [&, input](const std::string& datatype, const std::uint8_t* data, std::size_t size) {
                           last_message = std::chrono::steady_clock::now();
                           any = true;
                           const std::optional<io::SensorMessage> m = input->decode(datatype, {data, size});
                           if (!m) return;
                           const TimeNs stamp = std::visit([](const auto& v) { return v.stamp; }, *m);
                           if (report.first_stamp == 0) report.first_stamp = stamp;
                           report.last_stamp = std::max(report.last_stamp, stamp);
                           odometry.push(*m);
                         });
  };
  subscribe(config.sensors.topics.imu, io::SensorRole::kImu);
  subscribe(config.sensors.topics.lidar, io::SensorRole::kLidar);
  if (camera) subscribe(config.sensors.topics.camera, io::SensorRole::kCamera);
  fmt::print(stderr, "hylivo ros: subscribed to {}, {}{}{}; publishing {}/odometry, {}/path, {}/cloud_registered, /tf\n",
             config.sensors.topics.imu, config.sensors.topics.lidar, camera ? ", " : "",
             camera ? config.sensors.topics.camera : "", options.ns, options.ns, options.ns);
  const auto idle = std::chrono::duration<double>(options.idle_exit_s);
  while (transport->ok()) {
    transport->spin_once(0.05);
    if (options.idle_exit_s > 0 && any && std::chrono::steady_clock::now() - last_message > idle) break;
  }
  transport->spin_once(0.0);  // what is still queued is processed: nothing received is dropped
  odometry.finish();
  report.steps = sink.steps();
}

}  // namespace hylivo::ros1
