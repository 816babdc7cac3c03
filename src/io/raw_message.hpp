#pragma once
// A serialized ROS message whose datatype/md5/definition are carried by the
// instance (as topic_tools::ShapeShifter does), so rosbag::Bag::write can store
// any message type from raw bytes. Internal to io; include only in .cpp files.
#include <cstdint>
#include <cstring>
#include <string>

#include <ros/message_traits.h>
#include <ros/serialization.h>

namespace hylivo::io::detail {

struct RawMessage {
  const std::string* datatype = nullptr;
  const std::string* md5 = nullptr;
  const std::string* definition = nullptr;
  const std::uint8_t* data = nullptr;
  std::uint32_t size = 0;
};

}  // namespace hylivo::io::detail

namespace ros::message_traits {
template <>
struct MD5Sum<hylivo::io::detail::RawMessage> {
  static const char* value(const hylivo::io::detail::RawMessage& m) { return m.md5->c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct DataType<hylivo::io::detail::RawMessage> {
  static const char* value(const hylivo::io::detail::RawMessage& m) { return m.datatype->c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct Definition<hylivo::io::detail::RawMessage> {
  static const char* value(const hylivo::io::detail::RawMessage& m) { return m.definition->c_str(); }
  static const char* value() { return ""; }
};
}  // namespace ros::message_traits

namespace ros::serialization {
template <>
struct Serializer<hylivo::io::detail::RawMessage> {
  template <typename Stream>
  static void write(Stream& stream, const hylivo::io::detail::RawMessage& m) {
    if (m.size > 0) std::memcpy(stream.advance(m.size), m.data, m.size);
  }
  static std::uint32_t serializedLength(const hylivo::io::detail::RawMessage& m) { return m.size; }
};
}  // namespace ros::serialization
