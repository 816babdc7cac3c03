#pragma once
// Bounds-checked little-endian reader over a serialized ROS1 message
// (internal to io). Every read checks the remaining size first and throws
// hylivo::Error(kBadData) instead of reading out of range.
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>

#include <hylivo/common/error.hpp>
#include <hylivo/common/types.hpp>

namespace hylivo::io::detail {

class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, const char* what) : bytes_(bytes), what_(what) {}

  template <class T>
  T get() {
    static_assert(std::is_arithmetic_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  /// Pointer to the next `n` bytes (checked), advancing past them.
  const std::uint8_t* take(std::size_t n) {
    if (n > bytes_.size() - pos_) {
      fail(ErrorCode::kBadData, "{} message is truncated or malformed (needs {} bytes at offset {}, has {}); the bag may be damaged",
           what_, n, pos_, bytes_.size() - pos_);
    }
    const std::uint8_t* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }
  std::string get_string() {
    const auto n = get<std::uint32_t>();
    const auto* p = take(n);
    return {reinterpret_cast<const char*>(p), n};
  }
  /// Reads a uint32 length prefix and checks `length * element_size` bytes remain.
  std::uint32_t get_array_length(std::size_t element_size) {
    const auto n = get<std::uint32_t>();
    if (element_size > 0 && static_cast<std::uint64_t>(n) * element_size > bytes_.size() - pos_) {
      fail(ErrorCode::kBadData, "{} message is malformed: array of {} elements does not fit in the {} bytes left",
           what_, n, bytes_.size() - pos_);
    }
    return n;
  }
  TimeNs get_time() {
    const auto sec = get<std::uint32_t>();
    const auto nsec = get<std::uint32_t>();
    return static_cast<TimeNs>(sec) * kNsPerSec + static_cast<TimeNs>(nsec);
  }
  /// std_msgs/Header: returns the stamp (seq and frame_id skipped).
  TimeNs get_header_stamp() {
    (void)get<std::uint32_t>();
    const TimeNs stamp = get_time();
    const auto n = get<std::uint32_t>();
    (void)take(n);
    return stamp;
  }
  void skip(std::size_t n) { (void)take(n); }
  [[nodiscard]] std::size_t remaining() const { return bytes_.size() - pos_; }
  [[nodiscard]] const char* what() const { return what_; }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  const char* what_;
};

}  // namespace hylivo::io::detail
