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

/// One chunk record of a bag, as the structural check found it.
struct ChunkRecord {
  std::uint64_t offset = 0;    ///< byte offset of the record in the file
  std::uint64_t data_pos = 0;  ///< byte offset of its (compressed) data
  std::uint32_t data_len = 0;  ///< compressed bytes
  std::uint32_t size = 0;      ///< uncompressed bytes
  std::string compression;     ///< "none", "bz2", "lz4"
};

/// Where one message is: chunk (index into BagIndex::chunks) and the offset
/// of its message record inside the uncompressed chunk.
struct IndexEntry {
  TimeNs time = 0;
  std::uint32_t chunk = 0;
  std::uint32_t offset = 0;
};

/// The index of a bag as rosbag_storage builds it: per connection, the entries
/// of the chunks in chunk-info order, stable-sorted by time (a std::multiset
/// inserts equal times last).
struct BagIndex {
  std::vector<ChunkRecord> chunks;  ///< file order
  std::map<std::uint32_t, std::vector<IndexEntry>> by_connection;
};

/// Decompresses one chunk's data into `dst` (resized to `size`); false with
/// `error` when it does not decompress to exactly `size` bytes.
bool decompress_chunk(const std::string& compression, std::span<const std::uint8_t> src, std::uint32_t size,
                      std::vector<std::uint8_t>& dst, std::string& error);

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
  /// Checks the structure of the whole file without decompressing a chunk
  /// (every record in bounds, known chunk compressions, every index entry
  /// inside its chunk, every chunk info pointing at a chunk) before
  /// rosbag_storage, which trusts these offsets, reads the index; fills
  /// `index` when given. False (and damage()) when anything is inconsistent.
  /// The records inside a chunk are checked when it is read (BagReader).
  bool validate(BagIndex* index = nullptr);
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
    std::uint64_t data_pos = 0;
    std::uint32_t data_len = 0;
  };
  /// read_data: the data of connection and index records; read_chunks: also of chunks.
  bool read_record(Record& rec, bool read_data, bool read_chunks = true);
  bool load_next_chunk();
  bool parse_chunk(const std::vector<std::uint8_t>& chunk, std::uint64_t chunk_offset);
  bool check_index(const Record& rec, const ChunkRecord& chunk, std::uint32_t chunk_index,
                   std::vector<std::pair<std::uint32_t, IndexEntry>>& entries);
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
  std::size_t next_pending_ = 0;
};

/// The message record at `offset` of an uncompressed chunk: its connection id
/// and data (bounds-checked; false with `error` when it is not a message record).
bool message_record(std::span<const std::uint8_t> chunk, std::uint32_t offset, std::uint32_t& connection,
                    std::span<const std::uint8_t>& data, std::string& error);

/// Parses `len=name=value` fields of a record header (false when malformed).
bool parse_record_header(std::span<const std::uint8_t> bytes, std::map<std::string, std::string>& out);

}  // namespace hylivo::io::detail
