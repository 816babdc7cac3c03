#include <sys/wait.h>

#include <gtest/gtest.h>

#include <hylivo/io/bag_info.hpp>

#include "stream_fixture.hpp"
#include "test_util.hpp"

namespace hylivo::io {
namespace {

TEST(BagInfo, CountsRatesSpanAndCompressionMatchRosbagInfo) {
  const auto dir = test::temp_dir("i");
  test::write_recording(dir / "a.bag", Compression::kLz4);
  const BagInfo info = read_bag_info(dir / "a.bag");
  EXPECT_EQ(info.messages, 230U);
  EXPECT_EQ(info.start, test::kT0);
  EXPECT_EQ(info.end, test::imu_at(199).stamp);
  EXPECT_FALSE(info.recovered);
  ASSERT_EQ(info.topics.size(), 3U);
  EXPECT_EQ(info.topics[0].topic, "/cam0");
  EXPECT_EQ(info.topics[0].count, 20U);
  EXPECT_NEAR(info.topics[0].rate_hz(), 20.0, 1e-9);
  EXPECT_EQ(info.topics[1].datatype, "sensor_msgs/Imu");
  EXPECT_EQ(info.topics[1].md5, "6a62c6daae103f4ff57a132d6f95cec2");
  EXPECT_NEAR(info.topics[1].rate_hz(), 200.0, 1e-9);
  EXPECT_EQ(info.chunks_by_compression.size(), 1U);
  EXPECT_GT(info.chunks_by_compression.at("lz4"), 1U);
  EXPECT_LT(info.compressed_bytes, info.uncompressed_bytes);
  // Debian's rosbag agrees on the counts and the chunk count.
  std::string out;
  ASSERT_EQ(test::run_command("/usr/bin/rosbag info " + (dir / "a.bag").string(), out), 0) << out;
  EXPECT_NE(out.find(fmt::format("lz4 [{}/{} chunks", info.chunks_by_compression.at("lz4"),
                                 info.chunks_by_compression.at("lz4"))), std::string::npos) << out;
  const std::string text = format_bag_info(info);
  EXPECT_NE(text.find("messages:    230"), std::string::npos) << text;
  EXPECT_NE(text.find("/imu"), std::string::npos) << text;
  EXPECT_NE(text.find("200.00 Hz : sensor_msgs/Imu"), std::string::npos) << text;
  // Every message read once, timed, under its compression.
  ASSERT_EQ(info.read.size(), 1U);
  const ReadThroughput& read = info.read.at("lz4");
  EXPECT_EQ(read.messages, 230U);
  EXPECT_EQ(read.bag_bytes, info.size_bytes);
  EXPECT_GT(read.seconds, 0.0);
  EXPECT_NE(text.find("read:        lz4: "), std::string::npos) << text;
  EXPECT_NE(text.find("MB/s of bag"), std::string::npos) << text;
  EXPECT_TRUE(read_bag_info(dir / "a.bag", {false, {}}).read.empty());
}

TEST(BagInfo, SeveralBagsAndDamagedBag) {
  const auto dir = test::temp_dir("i");
  test::write_recording(dir / "a.bag", Compression::kNone, {0.5, 0});
  test::write_recording(dir / "b.bag", Compression::kBz2, {0.5, 100});
  const BagInfo total = combine_bag_info({read_bag_info(dir / "a.bag"), read_bag_info(dir / "b.bag")});
  EXPECT_EQ(total.messages, 230U);
  EXPECT_EQ(total.topics[1].count, 200U);
  EXPECT_NEAR(total.topics[1].rate_hz(), 200.0, 1e-9);
  EXPECT_EQ(total.chunks_by_compression.size(), 2U);
  std::filesystem::resize_file(dir / "b.bag", std::filesystem::file_size(dir / "b.bag") / 2);
  const BagInfo cut = read_bag_info(dir / "b.bag");
  EXPECT_TRUE(cut.recovered);
  EXPECT_GT(cut.messages, 10U);
  EXPECT_LT(cut.messages, 115U);
  EXPECT_FALSE(cut.warnings.empty());
  EXPECT_NE(format_bag_info(cut).find("warning:"), std::string::npos);
}

TEST(BagInfo, HylivoInfoCommand) {
  const std::filesystem::path exe = std::filesystem::path(HYLIVO_BINARY_DIR) / "apps" / "hylivo" / "hylivo";
  if (!std::filesystem::exists(exe)) GTEST_SKIP() << "hylivo not built in this tree";
  const auto dir = test::temp_dir("cli");
  test::write_recording(dir / "a.bag", Compression::kNone, {0.5, 0});
  test::write_recording(dir / "b.bag", Compression::kBz2, {0.5, 100});
  std::string out;
  const std::string bags = (dir / "a.bag").string() + " " + (dir / "b.bag").string();
  ASSERT_EQ(test::run_command(exe.string() + " info " + bags, out), 0) << out;
  EXPECT_NE(out.find("path:        total"), std::string::npos) << out;
  EXPECT_NE(out.find("messages:    230"), std::string::npos) << out;
  ASSERT_EQ(test::run_command(exe.string() + " info --json " + bags, out), 0) << out;
  EXPECT_NE(out.find("\"total\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"rate_hz\": 200.0"), std::string::npos) << out;
  EXPECT_EQ(WEXITSTATUS(test::run_command(exe.string() + " info " + (dir / "none.bag").string(), out)), 4) << out;
  test::write_text(dir / "text.bag", "not a bag");
  EXPECT_EQ(WEXITSTATUS(test::run_command(exe.string() + " info " + (dir / "text.bag").string(), out)), 5) << out;
  EXPECT_NE(out.find("is not a ROS1 bag"), std::string::npos) << out;
}

}  // namespace
}  // namespace hylivo::io
