#include <hylivo/io/sensor_stream.hpp>

#include <algorithm>
#include <climits>
#include <map>
#include <unordered_map>

#include <hylivo/common/error.hpp>
#include <hylivo/io/bag_reader.hpp>
#include <hylivo/io/decoders.hpp>
#include <hylivo/io/stream_checks.hpp>

namespace hylivo::io {

namespace {
constexpr double kStandardGravity = 9.80665;
/// An error that must stop the stream even in non-strict mode.
struct HardError : Error {
  using Error::Error;
};
const char* role_label(SensorRole r) { return r == SensorRole::kImu ? "IMU" : r == SensorRole::kLidar ? "LiDAR" : "camera"; }
}  // namespace

struct SensorStream::Impl {
  SensorConfig sensors;
  StreamOptions options;
  std::vector<std::unique_ptr<BagReader>> readers;
  std::size_t current = 0;
  std::map<std::string, SensorRole> roles;
  TimeNs skip_until = 0, stop_after = 0, start = 0, end = 0;
  std::array<TimeNs, 3> last_stamp{};
  std::array<bool, 3> seen{};
  std::vector<std::string> warnings;
  std::map<std::string, std::pair<std::size_t, std::size_t>> warning_slots;  ///< kind -> (index, count)
  std::size_t reader_warnings_copied = 0;
  Counts counts;
  DecodeStats stats;
  LidarScan scan;
  double accel_scale = 1.0;

  void warn(const std::string& kind, const std::string& text);
  void data_problem(ErrorCode code, const std::string& kind, const std::string& text);
  void collect_reader_warnings();
  bool decode(const BagMessage& m, SensorRole role, SensorMessage& out);
  bool check_order(SensorRole role, TimeNs stamp, const std::string& topic);
};

void SensorStream::Impl::warn(const std::string& kind, const std::string& text) {
  auto [it, inserted] = warning_slots.try_emplace(kind, warnings.size(), 0);
  ++it->second.second;
  if (inserted) {
    warnings.push_back(text);
  } else {
    warnings[it->second.first] = fmt::format("{} (x{}, first shown)", text, it->second.second);
  }
}

void SensorStream::Impl::data_problem(ErrorCode code, const std::string& kind, const std::string& text) {
  if (options.strict) fail(code, "{} (strict mode; drop --strict to skip such messages)", text);
  ++counts.skipped;
  warn(kind, text);
}

void SensorStream::Impl::collect_reader_warnings() {
  const auto& w = readers[current]->warnings();
  for (const auto& text : w) {
    if (std::find(warnings.begin(), warnings.end(), text) == warnings.end()) warnings.push_back(text);
  }
}

bool SensorStream::Impl::check_order(SensorRole role, TimeNs stamp, const std::string& topic) {
  const auto i = static_cast<std::size_t>(role);
  if (seen[i]) {
    const TimeNs prev = last_stamp[i];
    if (stamp == prev) {
      data_problem(ErrorCode::kTimeOrder, "duplicate:" + topic, fmt::format("duplicated message on '{}' at {:.9f} s skipped", topic, to_seconds(stamp)));
      return false;
    }
    if (stamp < prev) {
      data_problem(ErrorCode::kTimeOrder, "backwards:" + topic, fmt::format("time goes backwards on '{}' ({:.9f} s after {:.9f} s); message "
                   "skipped (check the driver's stamps or the bag order)", topic, to_seconds(stamp), to_seconds(prev)));
      return false;
    }
    if (to_seconds(stamp - prev) > options.max_gap_s) {
      const std::string text = fmt::format("time jumps by {:.3f} s on '{}' at {:.9f} s (data missing?)",
                                           to_seconds(stamp - prev), topic, to_seconds(stamp));
      if (options.strict) fail(ErrorCode::kTimeOrder, "{} (strict mode; raise max_gap_s or drop --strict)", text);
      warn("jump:" + topic, text);
    }
  }
  seen[i] = true;
  last_stamp[i] = stamp;
  return true;
}

bool SensorStream::Impl::decode(const BagMessage& m, SensorRole role, SensorMessage& out) {
  const MessageKind kind = message_kind(m.connection->datatype);
  switch (kind) {
    case MessageKind::kImu: {
      ImuSample s;
      decode_imu(m.data, accel_scale, s);
      s.stamp += from_seconds(sensors.imu.time_offset_s);
      if (!check_order(role, s.stamp, m.connection->topic)) return false;
      out = s;
      ++counts.imu;
      return true;
    }
    case MessageKind::kPointCloud2:
    case MessageKind::kLivoxCustom:
    case MessageKind::kVelodyneScan: {
      stats.clear();
      if (kind == MessageKind::kPointCloud2) decode_pointcloud2(m.data, sensors.lidar, scan, stats);
      if (kind == MessageKind::kLivoxCustom) decode_livox_custom(m.data, scan, stats);
      if (kind == MessageKind::kVelodyneScan) decode_velodyne_scan(m.data, scan, stats);
      scan.stamp += from_seconds(sensors.lidar.time_offset_s);
      if (stats.nonfinite > 0) {
        counts.nonfinite_points += stats.nonfinite;
        warn("nonfinite", fmt::format("NaN/Inf LiDAR points dropped ({} in the scan at {:.9f} s)", stats.nonfinite,
                                      to_seconds(scan.stamp)));
      }
      if (scan.points.empty()) {
        data_problem(ErrorCode::kEmptyScan, "empty:" + m.connection->topic, fmt::format("empty LiDAR scan on '{}' at {:.9f} s skipped (no valid "
                     "points)", m.connection->topic, to_seconds(scan.stamp)));
        return false;
      }
      if (!check_order(role, scan.stamp, m.connection->topic)) return false;
      out = scan;
      ++counts.lidar;
      return true;
    }
    case MessageKind::kImage:
    case MessageKind::kCompressedImage: {
      ImageFrame f;
      if (kind == MessageKind::kImage) decode_image(m.data, f);
      else decode_compressed_image(m.data, f);
      if (f.image.cols != sensors.camera.width || f.image.rows != sensors.camera.height) {
        throw HardError(ErrorCode::kImageSize,
                        fmt::format("image on '{}' at {:.9f} s is {}x{} but sensors.camera.width/height say {}x{}; fix "
                                    "the camera calibration or the camera topic", m.connection->topic,
                                    to_seconds(f.stamp), f.image.cols, f.image.rows, sensors.camera.width,
                                    sensors.camera.height));
      }
      f.stamp += from_seconds(sensors.camera.time_offset_s);
      if (!check_order(role, f.stamp, m.connection->topic)) return false;
      out = std::move(f);
      ++counts.camera;
      return true;
    }
    default: break;
  }
  fail(ErrorCode::kUnsupported, "topic '{}' carries {}, which hylivo cannot decode", m.connection->topic,
       m.connection->datatype);
}

SensorStream::SensorStream(const std::vector<std::filesystem::path>& bags, const SensorConfig& sensors,
                           const StreamOptions& options)
    : impl_(std::make_unique<Impl>()) {
  auto& s = *impl_;
  s.sensors = sensors;
  s.options = options;
  s.accel_scale = sensors.imu.accel_unit == AccelUnit::kG ? kStandardGravity : 1.0;
  if (bags.empty()) fail(ErrorCode::kUsage, "no bag given; pass --bag BAG (several for a sequence)");
  s.roles[sensors.topics.imu] = SensorRole::kImu;
  s.roles[sensors.topics.lidar] = SensorRole::kLidar;
  const bool camera = options.camera && !sensors.topics.camera.empty();
  if (camera) s.roles[sensors.topics.camera] = SensorRole::kCamera;
  std::vector<std::string> topics;
  for (const auto& [topic, role] : s.roles) topics.push_back(topic);
  std::vector<const BagReader*> readers;
  for (const auto& bag : bags) {
    s.readers.push_back(std::make_unique<BagReader>(bag, topics, options.reader));
    readers.push_back(s.readers.back().get());
  }
  check_topic(readers, sensors.topics.imu, "sensors.topics.imu", SensorRole::kImu);
  check_topic(readers, sensors.topics.lidar, "sensors.topics.lidar", SensorRole::kLidar);
  if (camera) check_topic(readers, sensors.topics.camera, "sensors.topics.camera", SensorRole::kCamera);
  s.skip_until = readers.front()->begin_time() + from_seconds(options.start_skip_s);
  s.start = s.skip_until;
  s.end = readers.back()->end_time();
  s.stop_after = options.duration_s > 0 ? s.skip_until + from_seconds(options.duration_s) : INT64_MAX;
  if (s.end > s.stop_after) s.end = s.stop_after;
  if (options.start_skip_s > 0 && s.skip_until > s.end && !readers.back()->recovered()) {
    fail(ErrorCode::kConfig, "run.start_skip_s = {} s skips the whole recording ({:.1f} s long); lower it",
         options.start_skip_s, to_seconds(readers.back()->end_time() - readers.front()->begin_time()));
  }
  for (const auto* r : readers)
    for (const auto& w : r->warnings()) s.warnings.push_back(w);
}

SensorStream::~SensorStream() = default;

bool SensorStream::next(SensorMessage& out) {
  auto& s = *impl_;
  BagMessage m;
  while (s.current < s.readers.size()) {
    if (!s.readers[s.current]->next(m)) {
      s.collect_reader_warnings();
      ++s.current;
      continue;
    }
    if (m.time < s.skip_until) continue;
    if (m.time > s.stop_after) {
      s.current = s.readers.size();
      return false;
    }
    const auto role = s.roles.find(m.connection->topic);
    if (role == s.roles.end()) continue;
    try {
      if (s.decode(m, role->second, out)) return true;
    } catch (const HardError&) {
      throw;
    } catch (const Error& e) {
      const bool skippable = e.code() == ErrorCode::kBadData || e.code() == ErrorCode::kNonFinite;
      if (!skippable || s.options.strict) {
        fail(e.code(), "{} message on '{}' at {:.9f} s: {}", role_label(role->second), m.connection->topic,
             to_seconds(m.time), e.what());
      }
      s.data_problem(e.code(), "malformed:" + m.connection->topic, fmt::format("bad {} message on '{}' at {:.9f} s skipped: {}",
                     role_label(role->second), m.connection->topic, to_seconds(m.time), e.what()));
    }
  }
  return false;
}

TimeNs SensorStream::start_time() const { return impl_->start; }
TimeNs SensorStream::end_time() const { return impl_->end; }
const std::vector<std::string>& SensorStream::warnings() const { return impl_->warnings; }
SensorStream::Counts SensorStream::counts() const { return impl_->counts; }

}  // namespace hylivo::io
