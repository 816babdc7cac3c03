#include <hylivo/io/bag_reader.hpp>

#include <algorithm>
#include <optional>
#include <set>
#include <stdexcept>
#include <unordered_map>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <hylivo/common/error.hpp>

#include "bag_scanner.hpp"
#include "chunk_prefetcher.hpp"

namespace hylivo::io {

namespace {
/// One message of the indexed path, in delivery order.
struct OrderedMessage {
  TimeNs time = 0;
  std::uint32_t chunk = 0;          ///< index into the bag's chunks
  std::uint32_t offset = 0;         ///< of the message record in the uncompressed chunk
  std::uint32_t connection_id = 0;  ///< the bag's connection id
  std::uint32_t slot = 0;           ///< index into connections
};
}  // namespace

struct BagReader::Impl {
  std::filesystem::path path;
  std::set<std::string> topics;  ///< empty: all
  BagReadOptions options;
  std::vector<BagConnection> connections;
  std::vector<std::string> warnings;
  TimeNs begin = 0, end = 0;
  // indexed path: rosbag_storage's order, chunks read by the prefetcher
  rosbag::Bag bag;
  std::unordered_map<std::string, std::size_t> by_topic_type;  ///< topic + '\n' + md5 -> connection
  std::vector<OrderedMessage> order;
  std::vector<detail::ChunkRecord> chunks;   ///< until the prefetcher starts
  std::vector<std::uint32_t> sequence;       ///< chunks in the order first needed (until it starts)
  std::vector<std::uint32_t> sequence_pos;   ///< per chunk: its position in `sequence`
  std::vector<std::size_t> last_use;         ///< per chunk: index in `order` of its last message
  std::unique_ptr<detail::ChunkPrefetcher> prefetcher;
  std::shared_ptr<const detail::ChunkData> current;  ///< chunk of the last message returned
  std::size_t next_index = 0;
  // recovery path
  std::optional<detail::BagScanner> scanner;
  std::unordered_map<std::uint32_t, std::size_t> by_id;
  bool done = false;
  TimeNs last_time = 0;

  bool wanted(const std::string& topic) const { return topics.empty() || topics.count(topic) > 0; }
  void open_rosbag(detail::BagIndex& index);
  void build_order(rosbag::View& view, detail::BagIndex& index);
  void reset_rosbag();
  void open_recovery(const std::string& why);
  bool next_rosbag(BagMessage& out);
  bool next_recovery(BagMessage& out);
};

namespace {
TimeNs to_ns(const ros::Time& t) { return static_cast<TimeNs>(t.toNSec()); }
std::string key(const std::string& topic, const std::string& md5) { return topic + '\n' + md5; }
}  // namespace

void BagReader::Impl::open_rosbag(detail::BagIndex& index) {
  bag.open(path.string(), rosbag::bagmode::Read);
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    const std::string k = key(c->topic, c->md5sum);
    if (by_topic_type.count(k) > 0) continue;
    by_topic_type[k] = connections.size();
    connections.push_back({c->topic, c->datatype, c->md5sum, c->msg_def});
  }
  std::optional<rosbag::View> view;
  if (topics.empty()) {
    view.emplace(bag);
  } else {
    view.emplace(bag, rosbag::TopicQuery(std::vector<std::string>(topics.begin(), topics.end())));
  }
  if (view->size() > 0) {
    begin = to_ns(view->getBeginTime());
    end = to_ns(view->getEndTime());
  }
  build_order(*view, index);
}

// The view's order (a merge of the per-connection indexes), mapped to where
// each message is: the k-th message of a connection in the view is the k-th
// entry of that connection's index. No message data is read here.
void BagReader::Impl::build_order(rosbag::View& view, detail::BagIndex& index) {
  std::unordered_map<const void*, std::uint32_t> id_of_header;
  std::unordered_map<std::uint32_t, std::uint32_t> slot_of_id;
  for (const rosbag::ConnectionInfo* c : view.getConnections()) {
    id_of_header[c->header.get()] = c->id;
    slot_of_id[c->id] = static_cast<std::uint32_t>(by_topic_type.at(key(c->topic, c->md5sum)));
  }
  std::unordered_map<std::uint32_t, std::size_t> cursor;
  order.reserve(view.size());
  for (const rosbag::MessageInstance& m : view) {
    const auto id = id_of_header.find(m.getConnectionHeader().get());
    if (id == id_of_header.end()) throw std::runtime_error("a message of an unknown connection");
    const auto& entries = index.by_connection[id->second];
    std::size_t& k = cursor[id->second];
    if (k >= entries.size() || entries[k].time != to_ns(m.getTime())) {
      throw std::runtime_error("the index records and the chunk infos disagree");
    }
    const detail::IndexEntry& e = entries[k++];
    order.push_back({e.time, e.chunk, e.offset, id->second, slot_of_id[id->second]});
  }
  sequence_pos.assign(index.chunks.size(), 0);
  last_use.assign(index.chunks.size(), 0);
  std::vector<bool> seen(index.chunks.size(), false);
  for (std::size_t i = 0; i < order.size(); ++i) {
    const std::uint32_t c = order[i].chunk;
    if (!seen[c]) {
      seen[c] = true;
      sequence_pos[c] = static_cast<std::uint32_t>(sequence.size());
      sequence.push_back(c);
    }
    last_use[c] = i;
  }
  chunks = std::move(index.chunks);
}

void BagReader::Impl::reset_rosbag() {
  connections.clear();
  by_topic_type.clear();
  order.clear();
  chunks.clear();
  sequence.clear();
  sequence_pos.clear();
  last_use.clear();
  begin = end = 0;
}

void BagReader::Impl::open_recovery(const std::string& why) {
  // Pre-pass: connections (and time span) of the readable part.
  detail::BagScanner pre(path);
  detail::BagScanner::Message m;
  bool first = true;
  while (pre.next(m)) {
    const auto c = pre.connections().find(m.connection);
    if (c == pre.connections().end() || !wanted(c->second.topic)) continue;
    if (first) begin = m.time;
    first = false;
    end = std::max(end, m.time);
  }
  for (const auto& [id, c] : pre.connections()) {
    by_id[id] = connections.size();
    connections.push_back(c);
  }
  if (connections.empty()) {
    fail(ErrorCode::kBadBag, "bag '{}' is unreadable: {} ({}); nothing could be recovered", path.string(), why,
         pre.damage().value_or("no chunks"));
  }
  warnings.push_back(fmt::format("bag '{}': index unusable ({}); reading it chunk by chunk{}", path.string(), why,
                                 pre.damage() ? "; " + *pre.damage() + ", messages after that point are lost" : ""));
  scanner.emplace(path);
}

BagReader::BagReader(const std::filesystem::path& path, const std::vector<std::string>& topics,
                     const BagReadOptions& options)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->topics.insert(topics.begin(), topics.end());
  impl_->options = options;
  // Missing file / not a bag: clear errors; a damaged bag never reaches
  // rosbag_storage, which trusts the offsets in the file.
  detail::BagScanner check(path);
  detail::BagIndex index;
  if (!check.validate(&index)) {
    impl_->open_recovery(check.damage().value_or("damaged"));
    return;
  }
  try {
    impl_->open_rosbag(index);
  } catch (const std::exception& e) {  // rosbag::BagException and inconsistencies
    impl_->reset_rosbag();
    impl_->open_recovery(e.what());
  }
}

BagReader::~BagReader() {
  impl_->current.reset();  // before the prefetcher whose window it counts against
  impl_->prefetcher.reset();
}

bool BagReader::Impl::next_rosbag(BagMessage& out) {
  if (next_index >= order.size()) return false;
  if (!prefetcher) {
    prefetcher = std::make_unique<detail::ChunkPrefetcher>(path, std::move(chunks), std::move(sequence),
                                                           std::max(options.threads, 0), options.window_bytes);
  }
  const OrderedMessage& m = order[next_index];
  const std::uint32_t pos = sequence_pos[m.chunk];
  current = prefetcher->get(pos);
  if (last_use[m.chunk] == next_index) prefetcher->release(pos);
  std::uint32_t connection = 0;
  std::string why = current->error;
  if (why.empty() && detail::message_record(current->bytes, m.offset, connection, out.data, why) &&
      connection != m.connection_id) {
    why = fmt::format("message record of connection {} where the index says {}", connection, m.connection_id);
  }
  if (!why.empty()) {
    warnings.push_back(fmt::format("bag '{}': damaged data after {:.3f} s ({}); the rest of this bag is skipped",
                                   path.string(), to_seconds(last_time), why));
    return false;
  }
  out.connection = &connections[m.slot];
  out.time = m.time;
  last_time = m.time;
  ++next_index;
  return true;
}

bool BagReader::Impl::next_recovery(BagMessage& out) {
  detail::BagScanner::Message m;
  while (scanner->next(m)) {
    const auto c = by_id.find(m.connection);
    if (c == by_id.end() || !wanted(connections[c->second].topic)) continue;
    out.connection = &connections[c->second];
    out.time = m.time;
    out.data = m.data;
    return true;
  }
  return false;
}

bool BagReader::next(BagMessage& out) {
  if (impl_->done) return false;
  const bool ok = impl_->scanner ? impl_->next_recovery(out) : impl_->next_rosbag(out);
  if (!ok) {
    impl_->done = true;
    impl_->current.reset();
    impl_->prefetcher.reset();  // stops and joins the threads, frees the window
  }
  return ok;
}

const std::vector<BagConnection>& BagReader::connections() const { return impl_->connections; }
TimeNs BagReader::begin_time() const { return impl_->begin; }
TimeNs BagReader::end_time() const { return impl_->end; }
std::vector<BagReader::TopicStats> BagReader::index_stats() const {
  std::vector<TopicStats> out;
  if (impl_->scanner) return out;
  std::set<std::string> seen;
  for (const auto& c : impl_->connections) {
    if (!seen.insert(c.topic).second) continue;
    rosbag::View v(impl_->bag, rosbag::TopicQuery(c.topic));
    TopicStats t{c.topic, v.size(), 0, 0};
    if (t.count > 0) {
      t.first = to_ns(v.getBeginTime());
      t.last = to_ns(v.getEndTime());
    }
    out.push_back(t);
  }
  return out;
}

bool BagReader::recovered() const { return impl_->scanner.has_value(); }
const std::vector<std::string>& BagReader::warnings() const { return impl_->warnings; }

}  // namespace hylivo::io
