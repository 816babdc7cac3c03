#include "bag_scanner.hpp"

#include <algorithm>
#include <cstring>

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

bool BagScanner::read_record(Record& rec, bool read_data) {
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
  if (read_data && (op == kOpChunk || op == kOpConnection || op == 0x04)) {
    rec.data.resize(data_len);
    in_.read(reinterpret_cast<char*>(rec.data.data()), data_len);
    if (!in_) {
      set_damage(pos_, "read error");
      return false;
    }
  } else {
    rec.data.resize(0);
    rec.header["__data_len"] = std::to_string(data_len);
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

namespace {
bool decompress(const std::string& compression, std::vector<std::uint8_t>& src, std::uint32_t size,
                std::vector<std::uint8_t>& dst, std::string& error) {
  dst.resize(size);
  if (compression == "none") {
    if (src.size() != size) {
      error = "uncompressed chunk size mismatch";
      return false;
    }
    dst = src;
    return true;
  }
  unsigned int out_size = size;
  if (compression == "bz2") {
    const int rc = BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(dst.data()), &out_size,
                                              reinterpret_cast<char*>(src.data()), static_cast<unsigned>(src.size()), 0, 0);
    if (rc != BZ_OK || out_size != size) {
      error = fmt::format("bz2 chunk does not decompress (error {})", rc);
      return false;
    }
    return true;
  }
  if (compression == "lz4") {
    const int rc = roslz4_buffToBuffDecompress(reinterpret_cast<char*>(src.data()), static_cast<unsigned>(src.size()),
                                               reinterpret_cast<char*>(dst.data()), &out_size);
    if (rc != ROSLZ4_OK || out_size != size) {
      error = fmt::format("lz4 chunk does not decompress (error {})", rc);
      return false;
    }
    return true;
  }
  error = fmt::format("unknown chunk compression '{}'", compression);
  return false;
}
}  // namespace

bool BagScanner::parse_chunk(const std::vector<std::uint8_t>& chunk, std::uint64_t chunk_offset) {
  std::size_t pos = 0;
  record_starts_.clear();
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
      record_starts_.push_back(static_cast<std::uint32_t>(pos));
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
      if (!decompress(comp->second, rec.data, size, chunk_, error)) {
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

bool BagScanner::check_index(const Record& rec, const std::vector<std::uint32_t>& message_offsets) {
  std::uint32_t ver = 0, count = 0;
  if (!field_u32(rec.header, "ver", ver) || !field_u32(rec.header, "count", count) ||
      rec.data.size() != static_cast<std::size_t>(count) * 12) {
    set_damage(rec.offset, "malformed index record");
    return false;
  }
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint32_t offset = read_u32(rec.data.data() + i * 12 + 8);
    if (!std::binary_search(message_offsets.begin(), message_offsets.end(), offset)) {
      set_damage(rec.offset, "index entry does not point at a message of its chunk");
      return false;
    }
  }
  return true;
}

bool BagScanner::validate() {
  pos_ = kMagicSize;
  Record rec;
  std::vector<std::uint32_t> offsets;      // message record offsets in the last chunk
  std::vector<std::uint64_t> chunk_starts;
  std::vector<std::uint64_t> chunk_refs;   // chunk_pos of chunk info records
  while (!damage_ && read_record(rec, true)) {
    const int op = op_of(rec.header);
    if (op == kOpChunk) {
      std::uint32_t size = 0;
      std::string error;
      const auto comp = rec.header.find("compression");
      if (!field_u32(rec.header, "size", size) || size > kMaxChunk || comp == rec.header.end() ||
          !decompress(comp->second, rec.data, size, chunk_, error)) {
        set_damage(rec.offset, error.empty() ? "malformed chunk header" : error);
        break;
      }
      chunk_starts.push_back(rec.offset);
      pending_.clear();
      if (!parse_chunk(chunk_, rec.offset)) break;
      offsets = record_starts_;  // index entries hold the offset of the message record in the chunk
      std::sort(offsets.begin(), offsets.end());
    } else if (op == 0x04) {
      if (!check_index(rec, offsets)) break;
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
  for (const std::uint64_t p : chunk_refs) {
    if (!damage_ && !std::binary_search(chunk_starts.begin(), chunk_starts.end(), p)) {
      set_damage(p, "chunk info points at no chunk");
    }
  }
  if (!damage_ && chunk_refs.size() != chunk_starts.size()) set_damage(pos_, "index incomplete (bag not closed?)");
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
    stats.compressed_bytes += std::stoull(rec.header["__data_len"]);
  }
  pos_ = saved;
  return stats;
}

}  // namespace hylivo::io::detail
