#include <hylivo/io/stream_checks.hpp>

#include <map>

#include <hylivo/common/error.hpp>
#include <hylivo/io/message_types.hpp>

namespace hylivo::io {

MessageKind message_kind(const std::string& datatype) {
  static const std::map<std::string, MessageKind> kinds = {
      {msg::kImu.datatype, MessageKind::kImu},
      {msg::kPointCloud2.datatype, MessageKind::kPointCloud2},
      {msg::kLivoxCustom.datatype, MessageKind::kLivoxCustom},
      {msg::kLivox2Custom.datatype, MessageKind::kLivoxCustom},
      {msg::kVelodyneScan.datatype, MessageKind::kVelodyneScan},
      {msg::kImage.datatype, MessageKind::kImage},
      {msg::kCompressedImage.datatype, MessageKind::kCompressedImage},
      {msg::kNavSatFix.datatype, MessageKind::kNavSatFix}};
  const auto it = kinds.find(datatype);
  return it == kinds.end() ? MessageKind::kOther : it->second;
}

namespace {

const char* role_name(SensorRole r) {
  switch (r) {
    case SensorRole::kImu: return "an IMU (sensor_msgs/Imu)";
    case SensorRole::kLidar: return "a LiDAR (sensor_msgs/PointCloud2, livox_ros_driver[2]/CustomMsg, velodyne_msgs/VelodyneScan)";
    case SensorRole::kCamera: return "a camera (sensor_msgs/Image or sensor_msgs/CompressedImage)";
  }
  return "";
}

bool fits(SensorRole role, MessageKind k) {
  switch (role) {
    case SensorRole::kImu: return k == MessageKind::kImu;
    case SensorRole::kLidar:
      return k == MessageKind::kPointCloud2 || k == MessageKind::kLivoxCustom || k == MessageKind::kVelodyneScan;
    case SensorRole::kCamera: return k == MessageKind::kImage || k == MessageKind::kCompressedImage;
  }
  return false;
}

const std::string& known_md5(MessageKind k) {
  static const std::string none;
  switch (k) {
    case MessageKind::kImu: return msg::kImu.md5;
    case MessageKind::kPointCloud2: return msg::kPointCloud2.md5;
    case MessageKind::kLivoxCustom: return msg::kLivoxCustom.md5;
    case MessageKind::kVelodyneScan: return msg::kVelodyneScan.md5;
    case MessageKind::kImage: return msg::kImage.md5;
    case MessageKind::kCompressedImage: return msg::kCompressedImage.md5;
    case MessageKind::kNavSatFix: return msg::kNavSatFix.md5;
    case MessageKind::kOther: break;
  }
  return none;
}

std::string topic_list(const std::vector<const BagReader*>& bags) {
  std::map<std::string, std::string> topics;
  for (const auto* b : bags)
    for (const auto& c : b->connections()) topics[c.topic] = c.datatype;
  std::string out;
  for (const auto& [t, type] : topics) out += (out.empty() ? "" : ", ") + t + " (" + type + ")";
  return out.empty() ? "none" : out;
}

}  // namespace

void check_topic(const std::vector<const BagReader*>& bags, const std::string& topic, const std::string& key,
                 SensorRole role) {
  bool found = false;
  for (const auto* b : bags) {
    for (const auto& c : b->connections()) {
      if (c.topic != topic) continue;
      found = true;
      const MessageKind kind = message_kind(c.datatype);
      if (kind == MessageKind::kOther) {
        fail(ErrorCode::kUnsupported, "topic '{}' ({}) carries {}, which hylivo cannot decode; it needs {}", topic, key,
             c.datatype, role_name(role));
      }
      if (!fits(role, kind)) {
        fail(ErrorCode::kTopic, "topic '{}' ({}) carries {}, but it should be {}; set {} to the right topic", topic, key,
             c.datatype, role_name(role), key);
      }
      if (c.md5 != known_md5(kind)) {
        fail(ErrorCode::kUnsupported, "topic '{}' has {} with md5 {} but hylivo decodes md5 {} (a different message "
             "definition); re-record or migrate the bag", topic, c.datatype, c.md5, known_md5(kind));
      }
    }
  }
  if (!found) {
    fail(ErrorCode::kTopic, "topic '{}' ({}) is not in the bag(s); topics present: {}; set {} in the config", topic,
         key, topic_list(bags), key);
  }
}

}  // namespace hylivo::io
