#pragma once
// Little-endian append-only buffer in ROS1 wire format (internal to io).
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include <hylivo/io/ros_serialize.hpp>

namespace hylivo::io::detail {

class ByteWriter {
 public:
  explicit ByteWriter(std::size_t reserve = 0) { bytes_.reserve(reserve); }
  template <class T>
  void put(T value) {
    static_assert(std::is_arithmetic_v<T>);
    const auto offset = bytes_.size();
    bytes_.resize(offset + sizeof(T));
    std::memcpy(bytes_.data() + offset, &value, sizeof(T));
  }
  void put_bytes(const void* data, std::size_t size) {
    const auto offset = bytes_.size();
    bytes_.resize(offset + size);
    if (size > 0) std::memcpy(bytes_.data() + offset, data, size);
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    put_bytes(s.data(), s.size());
  }
  void put_time(TimeNs t) {
    put(static_cast<std::uint32_t>(t / kNsPerSec));
    put(static_cast<std::uint32_t>(t % kNsPerSec));
  }
  void put_header(const RosHeader& h) {
    put(h.seq);
    put_time(h.stamp);
    put_string(h.frame_id);
  }
  [[nodiscard]] std::size_t size() const { return bytes_.size(); }
  std::uint8_t* at(std::size_t offset) { return bytes_.data() + offset; }
  void resize(std::size_t n) { bytes_.resize(n); }
  Bytes take() { return std::move(bytes_); }

 private:
  Bytes bytes_;
};

}  // namespace hylivo::io::detail
