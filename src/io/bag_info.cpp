#include <hylivo/io/bag_info.hpp>

#include <algorithm>
#include <chrono>
#include <ctime>

#include <fmt/format.h>

#include <hylivo/io/bag_reader.hpp>

#include "bag_scanner.hpp"

namespace hylivo::io {

namespace {

std::string human_size(std::uint64_t bytes) {
  const char* units[] = {"B", "KB", "MB", "GB", "TB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  return fmt::format("{:.1f} {}", v, units[u]);
}

std::string utc_time(TimeNs t) {
  const std::time_t s = static_cast<std::time_t>(t / kNsPerSec);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%b %d %Y %H:%M:%S", &tm);
  return fmt::format("{}.{:02d} UTC ({:.6f})", buf, static_cast<int>((t % kNsPerSec) / 10'000'000), to_seconds(t));
}

}  // namespace

namespace {
std::string compression_label(const std::map<std::string, std::size_t>& chunks) {
  std::string label;
  for (const auto& [c, n] : chunks) label += (label.empty() ? "" : "+") + c;
  return label.empty() ? "none" : label;
}
}  // namespace

BagInfo read_bag_info(const std::filesystem::path& path, const BagInfoOptions& options) {
  BagInfo info;
  info.path = path;
  BagReader reader(path, {}, options.reader);  // all topics
  ReadThroughput read;
  info.recovered = reader.recovered();
  std::map<std::string, TopicInfo> topics;
  for (const auto& c : reader.connections()) {
    auto& t = topics[c.topic];
    t.topic = c.topic;
    t.datatype = c.datatype;
    t.md5 = c.md5;
  }
  const auto add = [&info](TopicInfo& t, std::size_t count, TimeNs first, TimeNs last) {
    if (count == 0) return;
    t.first = t.count == 0 ? first : std::min(t.first, first);
    t.last = std::max(t.last, last);
    t.count += count;
    info.start = info.messages == 0 ? first : std::min(info.start, first);
    info.end = std::max(info.end, last);
    info.messages += count;
  };
  if (!reader.recovered()) {
    for (const auto& s : reader.index_stats()) add(topics[s.topic], s.count, s.first, s.last);
  } else {
    const auto start = std::chrono::steady_clock::now();
    BagMessage m;  // index unusable: count what can be read
    while (reader.next(m)) {
      add(topics[m.connection->topic], 1, m.time, m.time);
      ++read.messages;
    }
    read.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  if (options.measure_read && !reader.recovered()) {
    const auto start = std::chrono::steady_clock::now();
    BagMessage m;
    while (reader.next(m)) ++read.messages;
    read.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  info.warnings = reader.warnings();
  for (auto& [name, t] : topics) info.topics.push_back(t);
  detail::BagScanner scanner(path);
  info.size_bytes = scanner.file_size();
  const detail::ChunkStats stats = scanner.chunk_stats();
  info.chunks_by_compression = stats.chunks_by_compression;
  info.compressed_bytes = stats.compressed_bytes;
  info.uncompressed_bytes = stats.uncompressed_bytes;
  if (options.measure_read || reader.recovered()) {
    read.bag_bytes = info.size_bytes;
    info.read[compression_label(info.chunks_by_compression)] = read;
    info.read_threads = reader.recovered() ? 0 : options.reader.threads;
  }
  return info;
}

BagInfo combine_bag_info(const std::vector<BagInfo>& bags) {
  BagInfo total;
  total.path = "total";
  std::map<std::string, TopicInfo> topics;
  bool first = true;
  for (const auto& b : bags) {
    if (b.messages > 0) {
      total.start = first ? b.start : std::min(total.start, b.start);
      total.end = first ? b.end : std::max(total.end, b.end);
      first = false;
    }
    total.size_bytes += b.size_bytes;
    total.messages += b.messages;
    total.compressed_bytes += b.compressed_bytes;
    total.uncompressed_bytes += b.uncompressed_bytes;
    total.recovered = total.recovered || b.recovered;
    for (const auto& [c, n] : b.chunks_by_compression) total.chunks_by_compression[c] += n;
    for (const auto& w : b.warnings) total.warnings.push_back(w);
    for (const auto& [c, r] : b.read) {
      auto& acc = total.read[c];
      acc.bag_bytes += r.bag_bytes;
      acc.messages += r.messages;
      acc.seconds += r.seconds;
    }
    total.read_threads = std::max(total.read_threads, b.read_threads);
    for (const auto& t : b.topics) {
      auto [it, inserted] = topics.try_emplace(t.topic, t);
      if (inserted) continue;
      auto& acc = it->second;
      if (acc.count == 0) acc.first = t.first;
      if (t.count > 0) acc.first = std::min(acc.first, t.first);
      acc.last = std::max(acc.last, t.last);
      acc.count += t.count;
    }
  }
  for (auto& [name, t] : topics) total.topics.push_back(t);
  return total;
}

std::string format_bag_info(const BagInfo& info) {
  std::string out;
  const auto line = [&out](const char* key, const std::string& value) { out += fmt::format("{:<13}{}\n", key, value); };
  line("path:", info.path.string());
  line("version:", info.version + (info.recovered ? " (index damaged: counted chunk by chunk)" : ""));
  line("duration:", fmt::format("{:.1f}s", info.duration_s()));
  line("start:", utc_time(info.start));
  line("end:", utc_time(info.end));
  line("size:", human_size(info.size_bytes));
  line("messages:", std::to_string(info.messages));
  std::string comp;
  std::size_t chunks = 0;
  for (const auto& [c, n] : info.chunks_by_compression) chunks += n;
  for (const auto& [c, n] : info.chunks_by_compression) {
    comp += fmt::format("{}{} [{}/{} chunks]", comp.empty() ? "" : ", ", c, n, chunks);
  }
  if (info.uncompressed_bytes > 0 && info.compressed_bytes != info.uncompressed_bytes) {
    comp += fmt::format("; {:.2f}%", 100.0 * static_cast<double>(info.compressed_bytes) /
                                         static_cast<double>(info.uncompressed_bytes));
  }
  line("compression:", comp.empty() ? "none [0 chunks]" : comp);
  std::size_t width = 0, type_width = 0;
  for (const auto& t : info.topics) {
    width = std::max(width, t.topic.size());
    type_width = std::max(type_width, t.datatype.size());
  }
  bool first = true;
  for (const auto& t : info.topics) {
    line(first ? "topics:" : "", fmt::format("{:<{}} {:>8} msgs {:>9.2f} Hz : {:<{}} [{}]", t.topic, width, t.count,
                                             t.rate_hz(), t.datatype, type_width, t.md5));
    first = false;
  }
  bool first_read = true;
  for (const auto& [c, r] : info.read) {
    line(first_read ? "read:" : "", fmt::format("{}: {} in {:.2f} s: {:.1f} MB/s of bag, {:.0f} msgs/s ({} threads)", c,
                                                human_size(r.bag_bytes), r.seconds, r.mb_per_s(), r.messages_per_s(),
                                                info.read_threads));
    first_read = false;
  }
  for (const auto& w : info.warnings) line("warning:", w);
  return out;
}

}  // namespace hylivo::io
