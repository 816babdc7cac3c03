#pragma once
// What `hylivo info` shows about a bag (like `rosbag info`).
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <hylivo/common/types.hpp>
#include <hylivo/io/bag_reader.hpp>

namespace hylivo::io {

struct TopicInfo {
  std::string topic;
  std::string datatype;
  std::string md5;
  std::size_t count = 0;
  TimeNs first = 0, last = 0;
  [[nodiscard]] double rate_hz() const {
    return count > 1 && last > first ? static_cast<double>(count - 1) / to_seconds(last - first) : 0.0;
  }
};

/// A timed read of every message (chunks decompressed as `hylivo run` does).
struct ReadThroughput {
  std::uint64_t bag_bytes = 0;
  std::size_t messages = 0;
  double seconds = 0.0;
  [[nodiscard]] double mb_per_s() const { return seconds > 0 ? static_cast<double>(bag_bytes) / 1e6 / seconds : 0.0; }
  [[nodiscard]] double messages_per_s() const { return seconds > 0 ? static_cast<double>(messages) / seconds : 0.0; }
};

struct BagInfo {
  std::filesystem::path path;
  std::string version = "2.0";
  std::uint64_t size_bytes = 0;
  TimeNs start = 0, end = 0;
  std::size_t messages = 0;
  std::map<std::string, std::size_t> chunks_by_compression;  ///< "none" / "bz2" / "lz4" -> chunks
  std::uint64_t compressed_bytes = 0, uncompressed_bytes = 0;
  bool recovered = false;                 ///< index unusable: counted chunk by chunk
  std::vector<std::string> warnings;
  std::vector<TopicInfo> topics;          ///< sorted by topic
  /// Read throughput per chunk compression ("bz2", "lz4", "none", "bz2+lz4" for
  /// a mixed bag); empty when not measured.
  std::map<std::string, ReadThroughput> read;
  int read_threads = 0;
  [[nodiscard]] double duration_s() const { return to_seconds(end - start); }
};

struct BagInfoOptions {
  bool measure_read = true;  ///< also read every message and time it
  BagReadOptions reader;     ///< threads and window of that read
};

/// Reads the index (rosbag_storage) and the chunk headers of `path` and, with
/// measure_read, every message (throws kFileNotFound / kBadBag).
BagInfo read_bag_info(const std::filesystem::path& path, const BagInfoOptions& options = {});
/// Several bags played in sequence: per topic counts summed, span over all.
BagInfo combine_bag_info(const std::vector<BagInfo>& bags);

/// Text like `rosbag info`.
std::string format_bag_info(const BagInfo& info);

}  // namespace hylivo::io
