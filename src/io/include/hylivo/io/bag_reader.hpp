#pragma once
// Raw messages from one ROS1 bag, in receive-time order: the order of Debian's
// rosbag_storage (rosbag::View with a topic query over the bag's index). The
// chunks are read and decompressed ahead of the caller by worker threads
// (BagReadOptions), in a byte-bounded window; the messages and their order do
// not depend on the thread count. A bag whose index is missing or damaged
// (truncated recording, cut file) is read chunk by chunk instead, up to the
// damage, with a warning saying where.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <hylivo/common/types.hpp>

namespace hylivo::io {

struct BagConnection {
  std::string topic;
  std::string datatype;
  std::string md5;
  std::string definition;
};

struct BagMessage {
  const BagConnection* connection = nullptr;  ///< valid while the reader lives
  TimeNs time = 0;                            ///< receive (record) time
  std::span<const std::uint8_t> data;         ///< valid until the next call of next()
};

struct BagReadOptions {
  /// Threads reading and decompressing chunks ahead of next() (0: next()
  /// reads each chunk itself when it needs it).
  int threads = 2;
  /// Decompressed chunks held at once (read ahead, or in use) at most; a
  /// single larger chunk is still read.
  std::size_t window_bytes = std::size_t{128} << 20;
};

class BagReader {
 public:
  /// Opens `path`; `topics` empty means all topics. Throws kFileNotFound or
  /// kBadBag (not a bag / nothing readable). Topics not in the bag are simply
  /// absent (check connections()). Reading ahead starts at the first next().
  BagReader(const std::filesystem::path& path, const std::vector<std::string>& topics = {},
            const BagReadOptions& options = {});
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  /// Next message; false at the end, or at damage (a warning is added).
  bool next(BagMessage& out);

  /// All connections of the bag (every topic, not only the selected ones).
  [[nodiscard]] const std::vector<BagConnection>& connections() const;
  /// Time span of the selected messages (from the index; 0 when recovered).
  [[nodiscard]] TimeNs begin_time() const;
  [[nodiscard]] TimeNs end_time() const;
  /// Per-topic message count and time span from the index (no message is
  /// read); empty when the bag is recovered (iterate with next() instead).
  struct TopicStats {
    std::string topic;
    std::size_t count = 0;
    TimeNs first = 0, last = 0;
  };
  [[nodiscard]] std::vector<TopicStats> index_stats() const;
  /// True when the index was unusable and the bag is read chunk by chunk.
  [[nodiscard]] bool recovered() const;
  [[nodiscard]] const std::vector<std::string>& warnings() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hylivo::io
