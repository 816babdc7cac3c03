#include "bag_scanner.hpp"
#include "bz2_decoder.hpp"

#include <algorithm>
#include <cstring>
#include <string_view>

#include <bzlib.h>
#include <roslz4/lz4s.h>

#include <hylivo/common/error.hpp>

namespace hylivo::io::detail {
namespace {

constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;
constexpr std::uint32_t kMaxHeader = 16U << 20;        // record headers are small
constexpr std::uint32_t kMaxChunk = 1U << 30;          // sanity limit on one chunk
constexpr std::uint8_t kOpMessage = 0x02, kOpChunk = 0x05, kOpConnection = 0x07;

std::uint32_t read_u32(const std::uint8_t* p) {
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

bool field_u32(const std::map<std::string, std::string>& h, const char* key, std::uint32_t& out) {
  const auto it = h.find(key);
  if (it == h.end() || it->second.size() != 4) return false;
  std::memcpy(&out, it->second.data(), 4);
  return true;
}

bool field_time(const std::map<std::string, std::string>& h, TimeNs& out) {
  const auto it = h.find("time");
  if (it == h.end() || it->second.size() != 8) return false;
  std::uint32_t sec = 0, nsec = 0;
  std::memcpy(&sec, it->second.data(), 4);
  std::memcpy(&nsec, it->second.data() + 4, 4);
  out = static_cast<TimeNs>(sec) * kNsPerSec + nsec;
  return true;
}

int op_of(const std::map<std::string, std::string>& h) {
  const auto it = h.find("op");
  return it == h.end() || it->second.size() != 1 ? -1 : static_cast<std::uint8_t>(it->second[0]);
}

}  // namespace

bool parse_record_header(std::span<const std::uint8_t> bytes, std::map<std::string, std::string>& out) {
  out.clear();
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    if (bytes.size() - pos < 4) return false;
    const std::uint32_t len = read_u32(bytes.data() + pos);
    pos += 4;
    if (len > bytes.size() - pos) return false;
    const auto* f = reinterpret_cast<const char*>(bytes.data() + pos);
    const auto* eq = static_cast<const char*>(std::memchr(f, '=', len));
    if (eq == nullptr) return false;
    out[std::string(f, eq)] = std::string(eq + 1, f + len);
    pos += len;
  }
  return true;
}

namespace {
/// The value of field `name` of a record header, without allocating; false when
/// absent or the header is malformed.
bool find_field(std::span<const std::uint8_t> header, std::string_view name, std::span<const std::uint8_t>& value) {
  std::size_t pos = 0;
  while (pos < header.size()) {
    if (header.size() - pos < 4) return false;
    const std::uint32_t len = read_u32(header.data() + pos);
    pos += 4;
    if (len > header.size() - pos) return false;
    const auto* f = reinterpret_cast<const char*>(header.data() + pos);
    const auto* eq = static_cast<const char*>(std::memchr(f, '=', len));
    if (eq == nullptr) return false;
    if (std::string_view(f, static_cast<std::size_t>(eq - f)) == name) {
      const auto start = static_cast<std::size_t>(eq + 1 - f);
      value = header.subspan(pos + start, len - start);
      return true;
    }
    pos += len;
  }
  return false;
}
}  // namespace

bool message_record(std::span<const std::uint8_t> chunk, std::uint32_t offset, std::uint32_t& connection,
                    std::span<const std::uint8_t>& data, std::string& error) {
  const std::size_t size = chunk.size();
  if (offset > size || size - offset < 8) {
    error = fmt::format("index entry at chunk byte {} is outside the chunk ({} bytes)", offset, size);
    return false;
  }
  const std::uint32_t hlen = read_u32(chunk.data() + offset);
  if (hlen > size - offset - 8) {
    error = fmt::format("message record at chunk byte {} has a header running past the chunk", offset);
    return false;
  }
  const std::uint32_t dlen = read_u32(chunk.data() + offset + 4 + hlen);
  if (dlen > size - offset - 8 - hlen) {
    error = fmt::format("message record at chunk byte {} has data running past the chunk", offset);
    return false;
  }
  const auto header = chunk.subspan(offset + 4, hlen);
  std::span<const std::uint8_t> op, conn;
  if (!find_field(header, "op", op) || op.size() != 1 || op[0] != kOpMessage || !find_field(header, "conn", conn) ||
      conn.size() != 4) {
    error = fmt::format("index entry at chunk byte {} does not point at a message record", offset);
    return false;
  }
  connection = read_u32(conn.data());
  data = chunk.subspan(offset + 8 + hlen, dlen);
  return true;
}

BagScanner::BagScanner(const std::filesystem::path& path) : path_(path), in_(path, std::ios::binary) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec) || !in_) {
    fail(ErrorCode::kFileNotFound, "bag '{}' not found; check the path", path.string());
  }
  file_size_ = std::filesystem::file_size(path, ec);
  char magic[kMagicSize] = {};
  in_.read(magic, kMagicSize);
  if (!in_ || std::memcmp(magic, kMagic, kMagicSize) != 0) {
    if (in_ && std::memcmp(magic, "#ROSBAG V", 9) == 0) {
      fail(ErrorCode::kBadBag, "bag '{}' has format version '{}'; only ROS1 bag v2.0 is supported (rosbag reindex / "
           "migrate it)", path.string(), std::string(magic + 9, 3));
    }
    fail(ErrorCode::kBadBag, "'{}' is not a ROS1 bag (it does not start with '#ROSBAG V2.0'); pass a .bag file",
         path.string());
  }
  pos_ = kMagicSize;
}

void BagScanner::set_damage(std::uint64_t offset, const std::string& what) {
  if (!damage_) damage_ = fmt::format("damaged at byte {} of {}: {}", offset, file_size_, what);
}

bool BagScanner::read_record(Record& rec, bool read_data, bool read_chunks) {
  rec.offset = pos_;
  if (pos_ == file_size_) return false;
  if (file_size_ - pos_ < 8) {
    set_damage(pos_, "file ends inside a record (truncated)");
    return false;
  }
  in_.seekg(static_cast<std::streamoff>(pos_));
  std::uint8_t len_bytes[4];
  in_.read(reinterpret_cast<char*>(len_bytes), 4);
  const std::uint32_t header_len = read_u32(len_bytes);
  if (!in_ || header_len > kMaxHeader || header_len > file_size_ - pos_ - 8) {
    set_damage(pos_, in_ ? "record header length out of range (corrupt or truncated)" : "read error");
    return false;
  }
  std::vector<std::uint8_t> header(header_len);
  in_.read(reinterpret_cast<char*>(header.data()), header_len);
  in_.read(reinterpret_cast<char*>(len_bytes), 4);
  const std::uint32_t data_len = read_u32(len_bytes);
  const std::uint64_t data_pos = pos_ + 8 + header_len;
  if (!in_ || !parse_record_header(header, rec.header) || op_of(rec.header) < 0) {
    set_damage(pos_, "malformed record header");
    return false;
  }
  if (data_len > file_size_ - data_pos) {
    set_damage(pos_, fmt::format("record data ({} bytes) runs past the end of the file (truncated)", data_len));
    return false;
  }
  const int op = op_of(rec.header);
  rec.data.clear();
  rec.data_pos = data_pos;
  rec.data_len = data_len;
  if (read_data && ((read_chunks && op == kOpChunk) || op == kOpConnection || op == 0x04)) {
    rec.data.resize(data_len);
    in_.read(reinterpret_cast<char*>(rec.data.data()), data_len);
    if (!in_) {
      set_damage(pos_, "read error");
      return false;
    }
  }
  pos_ = data_pos + data_len;
  return true;
}

void BagScanner::add_connection(const std::map<std::string, std::string>& header, std::span<const std::uint8_t> data) {
  std::uint32_t id = 0;
  std::map<std::string, std::string> fields;
  if (!field_u32(header, "conn", id) || !parse_record_header(data, fields)) return;
  BagConnection c;
  const auto topic = header.find("topic");
  c.topic = topic != header.end() ? topic->second : fields["topic"];
  c.datatype = fields["type"];
  c.md5 = fields["md5sum"];
  c.definition = fields["message_definition"];
  connections_.emplace(id, std::move(c));
}

bool decompress_chunk(const std::string& compression, std::span<const std::uint8_t> src, std::uint32_t size,
                      std::vector<std::uint8_t>& dst, std::string& error) {
  dst.resize(size);
  if (compression == "none") {
    if (src.size() != size) {
      error = "uncompressed chunk size mismatch";
      return false;
    }
    std::copy(src.begin(), src.end(), dst.begin());
    return true;
  }
  unsigned int out_size = size;
  if (compression == "bz2") {
    // hylivo's decoder (one per reading thread, its buffers kept); libbz2 for the obsolete randomised blocks.
    thread_local Bz2Decoder decoder;
    std::string why;
    const Bz2Status status = decoder.decompress(src, dst, why);
    if (status == Bz2Status::ok) return true;
    if (status == Bz2Status::corrupt) {
      error = fmt::format("bz2 chunk does not decompress ({})", why);
      return false;
    }
    // libbz2 and roslz4 take non-const pointers but do not write the source.
    auto* in = const_cast<char*>(reinterpret_cast<const char*>(src.data()));
    const int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(dst.data()), &out_size, in,
                                              static_cast<unsigned>(src.size()), 0, 0);
    if (rc != BZ_OK || out_size != size) {
      error = fmt::format("bz2 chunk does not decompress (error {})", rc);
      return false;
    }
    return true;
  }
  if (compression == "lz4") {
    auto* in = const_cast<char*>(reinterpret_cast<const char*>(src.data()));
    const int rc = roslz4_buffToBuffDecompress(in, static_cast<unsigned>(src.size()), reinterpret_cast<char*>(dst.data()),
                                               &out_size);
    if (rc != ROSLZ4_OK || out_size != size) {
      error = fmt::format("lz4 chunk does not decompress (error {})", rc);
      return false;
    }
    return true;
  }
  error = fmt::format("unknown chunk compression '{}'", compression);
  return false;
}

bool BagScanner::parse_chunk(const std::vector<std::uint8_t>& chunk, std::uint64_t chunk_offset) {
  std::size_t pos = 0;
  std::map<std::string, std::string> header;
  while (pos < chunk.size()) {
    if (chunk.size() - pos < 8) break;
    const std::uint32_t hlen = read_u32(chunk.data() + pos);
    if (hlen > chunk.size() - pos - 8) break;
    const std::uint32_t dlen = read_u32(chunk.data() + pos + 4 + hlen);
    if (dlen > chunk.size() - pos - 8 - hlen) break;
    if (!parse_record_header(std::span(chunk).subspan(pos + 4, hlen), header)) break;
    const auto data = std::span(chunk).subspan(pos + 8 + hlen, dlen);
    const int op = op_of(header);
    if (op == kOpConnection) {
      add_connection(header, data);
    } else if (op == kOpMessage) {
      Message m;
      if (!field_u32(header, "conn", m.connection) || !field_time(header, m.time)) break;
      m.data = data;
      pending_.push_back(m);
    } else {
      break;
    }
    pos += 8 + hlen + dlen;
  }
  if (pos != chunk.size()) {
    set_damage(chunk_offset, fmt::format("corrupt record inside the chunk (at byte {} of its {})", pos, chunk.size()));
    return false;
  }
  return true;
}

bool BagScanner::load_next_chunk() {
  Record rec;
  while (!damage_ && read_record(rec, true)) {
    const int op = op_of(rec.header);
    if (op == kOpConnection) {
      add_connection(rec.header, rec.data);
    } else if (op == kOpChunk) {
      std::uint32_t size = 0;
      std::string error;
      const auto comp = rec.header.find("compression");
      if (!field_u32(rec.header, "size", size) || size > kMaxChunk || comp == rec.header.end()) {
        set_damage(rec.offset, "malformed chunk header");
        return false;
      }
      if (!decompress_chunk(comp->second, rec.data, size, chunk_, error)) {
        set_damage(rec.offset, error);
        return false;
      }
      pending_.clear();
      next_pending_ = 0;
      parse_chunk(chunk_, rec.offset);
      std::stable_sort(pending_.begin(), pending_.end(), [](const Message& a, const Message& b) { return a.time < b.time; });
      if (!pending_.empty()) return true;
    }
  }
  return false;
}

bool BagScanner::next(Message& out) {
  while (next_pending_ >= pending_.size()) {
    if (damage_ || !load_next_chunk()) return false;
  }
  out = pending_[next_pending_++];
  return true;
}

bool BagScanner::check_index(const Record& rec, const ChunkRecord& chunk, std::uint32_t chunk_index,
                             std::vector<std::pair<std::uint32_t, IndexEntry>>& entries) {
  std::uint32_t ver = 0, count = 0, conn = 0;
  if (!field_u32(rec.header, "ver", ver) || !field_u32(rec.header, "count", count) ||
      !field_u32(rec.header, "conn", conn) || rec.data.size() != static_cast<std::size_t>(count) * 12) {
    set_damage(rec.offset, "malformed index record");
    return false;
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint8_t* e = rec.data.data() + static_cast<std::size_t>(i) * 12;
    const std::uint32_t offset = read_u32(e + 8);
    // A message record needs at least its two length fields.
    if (offset > chunk.size || chunk.size - offset < 8) {
      set_damage(rec.offset, "index entry points outside its chunk");
      return false;
    }
    const TimeNs time = static_cast<TimeNs>(read_u32(e)) * kNsPerSec + read_u32(e + 4);
    entries.push_back({conn, IndexEntry{time, chunk_index, offset}});
  }
  return true;
}

namespace {
bool known_compression(const std::string& c) { return c == "none" || c == "bz2" || c == "lz4"; }
}  // namespace

bool BagScanner::validate(BagIndex* index) {
  pos_ = kMagicSize;
  Record rec;
  std::vector<ChunkRecord> chunks;
  // Index entries of each chunk in file order: (connection, entry).
  std::vector<std::vector<std::pair<std::uint32_t, IndexEntry>>> chunk_entries;
  std::vector<std::uint64_t> chunk_refs;   // chunk_pos of chunk info records
  while (!damage_ && read_record(rec, true, false)) {
    const int op = op_of(rec.header);
    if (op == kOpChunk) {
      ChunkRecord c;
      const auto comp = rec.header.find("compression");
      if (!field_u32(rec.header, "size", c.size) || c.size > kMaxChunk || comp == rec.header.end()) {
        set_damage(rec.offset, "malformed chunk header");
        break;
      }
      c.compression = comp->second;
      if (!known_compression(c.compression)) {
        set_damage(rec.offset, fmt::format("unknown chunk compression '{}'", c.compression));
        break;
      }
      if (c.compression == "none" && rec.data_len != c.size) {
        set_damage(rec.offset, "uncompressed chunk size mismatch");
        break;
      }
      c.offset = rec.offset;
      c.data_pos = rec.data_pos;
      c.data_len = rec.data_len;
      chunks.push_back(std::move(c));
      chunk_entries.emplace_back();
    } else if (op == 0x04) {
      if (chunks.empty()) {
        set_damage(rec.offset, "index record before any chunk");
        break;
      }
      const auto last = static_cast<std::uint32_t>(chunks.size() - 1);
      if (!check_index(rec, chunks.back(), last, chunk_entries.back())) break;
    } else if (op == 0x06) {
      const auto it = rec.header.find("chunk_pos");
      if (it == rec.header.end() || it->second.size() != 8) {
        set_damage(rec.offset, "malformed chunk info record");
        break;
      }
      std::uint64_t p = 0;
      std::memcpy(&p, it->second.data(), 8);
      chunk_refs.push_back(p);
    } else if (op != kOpConnection && op != 0x03) {
      set_damage(rec.offset, fmt::format("unknown record op {}", op));
      break;
    }
  }
  std::vector<std::uint32_t> ref_chunks;  // chunk index of each chunk info, in chunk-info order
  for (const std::uint64_t p : chunk_refs) {
    const auto it = std::lower_bound(chunks.begin(), chunks.end(), p,
                                     [](const ChunkRecord& c, std::uint64_t off) { return c.offset < off; });
    if (it == chunks.end() || it->offset != p) {
      if (!damage_) set_damage(p, "chunk info points at no chunk");
      break;
    }
    ref_chunks.push_back(static_cast<std::uint32_t>(it - chunks.begin()));
  }
  if (!damage_ && chunk_refs.size() != chunks.size()) set_damage(pos_, "index incomplete (bag not closed?)");
  if (!damage_ && index != nullptr) {
    index->by_connection.clear();
    for (const std::uint32_t c : ref_chunks) {
      for (const auto& [conn, entry] : chunk_entries[c]) index->by_connection[conn].push_back(entry);
    }
    for (auto& [conn, entries] : index->by_connection) {
      std::stable_sort(entries.begin(), entries.end(),
                       [](const IndexEntry& a, const IndexEntry& b) { return a.time < b.time; });
    }
    index->chunks = std::move(chunks);
  }
  pending_.clear();
  connections_.clear();
  pos_ = kMagicSize;
  return !damage_;
}

ChunkStats BagScanner::chunk_stats() {
  ChunkStats stats;
  const std::uint64_t saved = pos_;
  pos_ = kMagicSize;
  Record rec;
  while (read_record(rec, false)) {
    if (op_of(rec.header) != kOpChunk) continue;
    std::uint32_t size = 0;
    const auto comp = rec.header.find("compression");
    if (comp == rec.header.end() || !field_u32(rec.header, "size", size)) break;
    ++stats.chunks_by_compression[comp->second];
    stats.uncompressed_bytes += size;
    stats.compressed_bytes += rec.data_len;
  }
  pos_ = saved;
  return stats;
}

}  // namespace hylivo::io::detail
