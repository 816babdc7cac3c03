#pragma once
// Sequential, bounds-checked reader of the ROS1 bag v2.0 record format
// (internal to io): walks the file record by record and chunk by chunk, so a
// truncated or partly corrupt bag is read up to the damage. Also gives the
// per-chunk statistics `hylivo info` shows (compression, sizes).
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <hylivo/common/types.hpp>
#include <hylivo/io/bag_reader.hpp>

namespace hylivo::io::detail {

struct ChunkStats {
  std::map<std::string, std::size_t> chunks_by_compression;  ///< "none", "bz2", "lz4"
  std::uint64_t compressed_bytes = 0;
  std::uint64_t uncompressed_bytes = 0;
};

class BagScanner {
 public:
  /// Checks the magic line (throws kFileNotFound / kBadBag).
  explicit BagScanner(const std::filesystem::path& path);

  struct Message {
    std::uint32_t connection = 0;
    TimeNs time = 0;
    std::span<const std::uint8_t> data;
  };
  /// Next message record of any connection, chunk order, time-sorted within a
  /// chunk. False at the end of the data or at damage (see damage()).
  bool next(Message& out);
  /// Checks the whole file (every chunk decompressed, every record in bounds,
  /// every index entry pointing at a message record of its chunk, every chunk
  /// info pointing at a chunk) before rosbag_storage, which trusts these
  /// offsets, reads it. False (and damage()) when anything is inconsistent.
  bool validate();
  /// Walks chunk headers only (no decompression) for statistics; stops at damage.
  ChunkStats chunk_stats();

  [[nodiscard]] const std::map<std::uint32_t, BagConnection>& connections() const { return connections_; }
  [[nodiscard]] const std::optional<std::string>& damage() const { return damage_; }
  [[nodiscard]] std::uint64_t file_size() const { return file_size_; }

 private:
  struct Record {
    std::map<std::string, std::string> header;
    std::vector<std::uint8_t> data;
    std::uint64_t offset = 0;
  };
  bool read_record(Record& rec, bool read_data);
  bool load_next_chunk();
  bool parse_chunk(const std::vector<std::uint8_t>& chunk, std::uint64_t chunk_offset);
  bool check_index(const Record& rec, const std::vector<std::uint32_t>& message_offsets);
  void set_damage(std::uint64_t offset, const std::string& what);
  void add_connection(const std::map<std::string, std::string>& header, std::span<const std::uint8_t> data);

  std::filesystem::path path_;
  std::ifstream in_;
  std::uint64_t file_size_ = 0;
  std::uint64_t pos_ = 0;
  std::map<std::uint32_t, BagConnection> connections_;
  std::optional<std::string> damage_;
  std::vector<std::uint8_t> chunk_;  ///< decompressed data of the current chunk
  std::vector<Message> pending_;     ///< messages of the current chunk, time-sorted
  std::vector<std::uint32_t> record_starts_;  ///< chunk offset of each pending_ record (before sorting)
  std::size_t next_pending_ = 0;
};

/// Parses `len=name=value` fields of a record header (false when malformed).
bool parse_record_header(std::span<const std::uint8_t> bytes, std::map<std::string, std::string>& out);

}  // namespace hylivo::io::detail
