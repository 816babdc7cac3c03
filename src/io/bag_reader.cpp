#include <hylivo/io/bag_reader.hpp>

#include <algorithm>
#include <optional>
#include <set>
#include <unordered_map>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <hylivo/common/error.hpp>

#include "bag_scanner.hpp"

namespace hylivo::io {

struct BagReader::Impl {
  std::filesystem::path path;
  std::set<std::string> topics;  ///< empty: all
  std::vector<BagConnection> connections;
  std::vector<std::string> warnings;
  TimeNs begin = 0, end = 0;
  std::vector<std::uint8_t> buffer;
  // rosbag path
  rosbag::Bag bag;
  std::optional<rosbag::View> view;
  std::optional<rosbag::View::iterator> it;
  std::unordered_map<std::string, std::size_t> by_topic_type;  ///< topic + '\n' + md5 -> connection
  // recovery path
  std::optional<detail::BagScanner> scanner;
  std::unordered_map<std::uint32_t, std::size_t> by_id;
  bool done = false;
  TimeNs last_time = 0;

  bool wanted(const std::string& topic) const { return topics.empty() || topics.count(topic) > 0; }
  void open_rosbag();
  void open_recovery(const std::string& why);
  bool next_rosbag(BagMessage& out);
  bool next_recovery(BagMessage& out);
};

namespace {
TimeNs to_ns(const ros::Time& t) { return static_cast<TimeNs>(t.toNSec()); }
std::string key(const std::string& topic, const std::string& md5) { return topic + '\n' + md5; }
}  // namespace

void BagReader::Impl::open_rosbag() {
  bag.open(path.string(), rosbag::bagmode::Read);
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections()) {
    const std::string k = key(c->topic, c->md5sum);
    if (by_topic_type.count(k) > 0) continue;
    by_topic_type[k] = connections.size();
    connections.push_back({c->topic, c->datatype, c->md5sum, c->msg_def});
  }
  if (topics.empty()) {
    view.emplace(bag);
  } else {
    view.emplace(bag, rosbag::TopicQuery(std::vector<std::string>(topics.begin(), topics.end())));
  }
  if (view->size() > 0) {
    begin = to_ns(view->getBeginTime());
    end = to_ns(view->getEndTime());
  }
  it.emplace(view->begin());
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

BagReader::BagReader(const std::filesystem::path& path, const std::vector<std::string>& topics)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->topics.insert(topics.begin(), topics.end());
  // Missing file / not a bag: clear errors; a damaged bag never reaches
  // rosbag_storage, which trusts the offsets in the file.
  detail::BagScanner check(path);
  if (!check.validate()) {
    impl_->open_recovery(check.damage().value_or("damaged"));
    return;
  }
  try {
    impl_->open_rosbag();
  } catch (const rosbag::BagException& e) {
    impl_->connections.clear();
    impl_->by_topic_type.clear();
    impl_->it.reset();
    impl_->view.reset();
    impl_->open_recovery(e.what());
  } catch (const std::exception& e) {
    impl_->connections.clear();
    impl_->by_topic_type.clear();
    impl_->it.reset();
    impl_->view.reset();
    impl_->open_recovery(e.what());
  }
}

BagReader::~BagReader() = default;

bool BagReader::Impl::next_rosbag(BagMessage& out) {
  try {
    if (*it == view->end()) return false;
    const rosbag::MessageInstance& m = **it;
    const auto found = by_topic_type.find(key(m.getTopic(), m.getMD5Sum()));
    if (found == by_topic_type.end()) {
      by_topic_type[key(m.getTopic(), m.getMD5Sum())] = connections.size();
      connections.push_back({m.getTopic(), m.getDataType(), m.getMD5Sum(), m.getMessageDefinition()});
    }
    out.connection = &connections[by_topic_type[key(m.getTopic(), m.getMD5Sum())]];
    out.time = to_ns(m.getTime());
    last_time = out.time;
    const std::uint32_t size = m.size();
    buffer.resize(size);
    ros::serialization::OStream stream(buffer.data(), size);
    m.write(stream);
    out.data = std::span<const std::uint8_t>(buffer.data(), size);
    ++*it;
    return true;
  } catch (const std::exception& e) {
    warnings.push_back(fmt::format("bag '{}': damaged data after {:.3f} s ({}); the rest of this bag is skipped",
                                   path.string(), to_seconds(last_time), e.what()));
    return false;
  }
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
  if (!ok) impl_->done = true;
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
