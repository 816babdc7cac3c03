// The read-ahead reader delivers exactly what rosbag_storage's View delivers
// (order, times, topics, bytes) for every compression, thread count and window,
// including equal receive times across topics and chunks that overlap in time.
#include <random>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <hylivo/io/bag_reader.hpp>
#include <hylivo/io/bag_writer.hpp>
#include <hylivo/io/sensor_stream.hpp>

#include "stream_fixture.hpp"
#include "test_util.hpp"

namespace hylivo::io {
namespace {

struct Delivered {
  std::string topic;
  TimeNs time = 0;
  std::vector<std::uint8_t> bytes;
  bool operator==(const Delivered&) const = default;
};

std::vector<Delivered> read_with_rosbag(const std::filesystem::path& path, const std::vector<std::string>& topics) {
  rosbag::Bag bag(path.string(), rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(topics));
  std::vector<Delivered> out;
  for (const rosbag::MessageInstance& m : view) {
    Delivered d{m.getTopic(), static_cast<TimeNs>(m.getTime().toNSec()), std::vector<std::uint8_t>(m.size())};
    ros::serialization::OStream stream(d.bytes.data(), m.size());
    m.write(stream);
    out.push_back(std::move(d));
  }
  return out;
}

std::vector<Delivered> read_with_reader(const std::filesystem::path& path, const std::vector<std::string>& topics,
                                        const BagReadOptions& options) {
  BagReader reader(path, topics, options);
  EXPECT_FALSE(reader.recovered());
  std::vector<Delivered> out;
  BagMessage m;
  while (reader.next(m)) out.push_back({m.connection->topic, m.time, {m.data.begin(), m.data.end()}});
  EXPECT_TRUE(reader.warnings().empty()) << reader.warnings().front();
  return out;
}

/// Three topics with equal receive times (ties across connections), record
/// times going back now and then (chunks overlapping in time), messages of
/// 40 B .. 60 KB in chunks of about 16 KB.
void write_awkward_bag(const std::filesystem::path& path, Compression c) {
  BagWriter w(path, c, 16 * 1024);
  std::mt19937 rng(3);
  for (int i = 0; i < 300; ++i) {
    TimeNs t = test::kT0 + (i / 3) * 5'000'000;
    if (i % 37 == 0 && i > 0) t -= 40'000'000;  // back in time
    std::vector<std::uint8_t> bytes(40 + rng() % (i % 10 == 0 ? 60000 : 400));
    for (auto& b : bytes) b = static_cast<std::uint8_t>(rng() % 7);  // compressible
    const std::string topic = i % 3 == 0 ? "/a" : i % 3 == 1 ? "/b" : "/c";
    w.write_raw(topic, t, "std_msgs/UInt8MultiArray", "82373f1612381bb6ee473b5cd6f5d89c", "uint8[] data\n", bytes);
  }
  w.close();
}

TEST(BagReader, SameMessagesInTheSameOrderAsRosbagForAnyThreadsAndWindow) {
  const auto dir = test::temp_dir("r");
  const std::vector<std::string> topics{"/a", "/c"};
  for (const Compression c : {Compression::kNone, Compression::kBz2, Compression::kLz4}) {
    const auto bag = dir / "awkward.bag";
    write_awkward_bag(bag, c);
    const std::vector<Delivered> want = read_with_rosbag(bag, topics);
    ASSERT_EQ(want.size(), 200U);
    for (const int threads : {0, 1, 2, 3}) {
      for (const std::size_t window : {std::size_t{1}, std::size_t{64} << 10, std::size_t{256} << 20}) {
        const auto got = read_with_reader(bag, topics, {threads, window});
        EXPECT_TRUE(got == want) << "compression " << static_cast<int>(c) << ", " << threads << " threads, window "
                                 << window;
      }
    }
  }
}

TEST(BagReader, StopsAtAChunkThatDoesNotDecompress) {
  const auto dir = test::temp_dir("r");
  for (const Compression c : {Compression::kBz2, Compression::kLz4}) {
    const auto bag = dir / "bad_chunk.bag";
    write_awkward_bag(bag, c);
    const std::size_t all = read_with_rosbag(bag, {"/a", "/b", "/c"}).size();
    {  // flip bytes in the middle of the file: inside some chunk's compressed data
      std::fstream f(bag, std::ios::in | std::ios::out | std::ios::binary);
      f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(bag) / 2));
      const char junk[8] = {'\x55', '\x55', '\x55', '\x55', '\x55', '\x55', '\x55', '\x55'};
      f.write(junk, sizeof junk);
    }
    for (const int threads : {0, 2}) {
      BagReader reader(bag, {}, {threads, std::size_t{1} << 20});
      BagMessage m;
      std::size_t n = 0;
      while (reader.next(m)) ++n;
      EXPECT_GT(n, 0U);
      EXPECT_LT(n, all);
      ASSERT_FALSE(reader.warnings().empty());
      EXPECT_NE(reader.warnings().back().find("damaged"), std::string::npos) << reader.warnings().back();
    }
  }
}

TEST(SensorStream, SameDecodedMessagesWithOneAndTwoReaderThreads) {
  const auto bag = test::temp_dir("r") / "rec.bag";
  test::write_recording(bag, Compression::kBz2);
  std::vector<std::vector<TimeNs>> stamps;
  std::vector<std::vector<double>> values;
  for (const int threads : {1, 2}) {
    StreamOptions options;
    options.reader.threads = threads;
    SensorStream s({bag}, test::recording_sensors(), options);
    SensorMessage m;
    stamps.emplace_back();
    values.emplace_back();
    while (s.next(m)) {
      std::visit([&](const auto& x) { stamps.back().push_back(x.stamp); }, m);
      if (const auto* i = std::get_if<ImuSample>(&m)) values.back().push_back(i->accel.x());
      if (const auto* l = std::get_if<LidarScan>(&m)) values.back().push_back(l->points.front().x);
      if (const auto* f = std::get_if<ImageFrame>(&m)) values.back().push_back(f->image.at<std::uint8_t>(0, 0));
    }
  }
  EXPECT_EQ(stamps[0].size(), 230U);
  EXPECT_EQ(stamps[0], stamps[1]);
  EXPECT_EQ(values[0], values[1]);
}

}  // namespace
}  // namespace hylivo::io
