#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <hylivo/io/bag_writer.hpp>

#include "test_util.hpp"

namespace hylivo::io {
namespace {

using test::run_command;
using test::temp_dir;

constexpr TimeNs kT0 = 1'700'000'000LL * kNsPerSec;

std::string bag_tool() { return std::string("/usr/bin/python3 ") + HYLIVO_SOURCE_DIR + "/src/io/tests/bag_tool.py"; }

std::vector<LidarPoint> make_points(int n) {
  std::vector<LidarPoint> pts(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    pts[static_cast<std::size_t>(i)] = {0.5F * static_cast<float>(i), -1.0F, 2.0F, static_cast<float>(i % 200),
                                        1000 * i, static_cast<std::uint16_t>(i % 16)};
  }
  return pts;
}

void write_all_types(const std::filesystem::path& path, Compression c) {
  BagWriter w(path, c, 4096);  // small chunks: several chunks per bag
  for (int i = 0; i < 10; ++i) {
    ImuSample s{kT0 + i * 5'000'000, {0.1 * i, 0.2, 0.3}, {0.0, 0.0, 9.80665}};
    w.write_imu("/imu", s, "imu", i % 2 == 1);
  }
  const auto pts = make_points(64);
  w.write_pointcloud2("/os_cloud_node/points", kT0 + 1'000'000, pts);
  w.write_livox_custom("/livox/lidar", kT0 + 2'000'000, pts);
  w.write_livox_custom("/livox2/lidar", kT0 + 2'500'000, pts, true);
  cv::Mat mono(54, 72, CV_8UC1, cv::Scalar(7));
  w.write_image("/cam0", kT0 + 3'000'000, mono);
  w.write_compressed_image("/cam0/compressed", kT0 + 4'000'000, mono, "jpeg");
  w.write_compressed_image("/cam1/compressed", kT0 + 4'500'000, mono, "png");
  w.write_navsatfix("/rtk", kT0 + 5'000'000, {2, 1, 22.5, 113.9, 40.25});
  std::array<Vlp16Block, 12> blocks{};
  std::vector<VelodynePacket> packets{make_vlp16_packet(kT0 + 6'000'000, blocks, 123)};
  w.write_velodyne_scan("/velodyne_packets", kT0 + 6'000'000, packets);
  EXPECT_EQ(w.message_count(), 18U);
  w.close();
}

class BagWriterTest : public ::testing::TestWithParam<Compression> {};

TEST_P(BagWriterTest, DebianToolsReadEveryTypeWithItsRealMd5) {
  const auto path = temp_dir("w") / "all.bag";
  write_all_types(path, GetParam());
  std::string out;
  ASSERT_EQ(run_command(bag_tool() + " dump " + path.string(), out), 0) << out;
  for (const char* conn : {"conn /imu sensor_msgs/Imu 6a62c6daae103f4ff57a132d6f95cec2",
                           "conn /os_cloud_node/points sensor_msgs/PointCloud2 1158d486dd51d683ce2f1be655c3c181",
                           "conn /livox/lidar livox_ros_driver/CustomMsg e4d6829bdfe657cb6c21a746c86b21a6",
                           "conn /livox2/lidar livox_ros_driver2/CustomMsg e4d6829bdfe657cb6c21a746c86b21a6",
                           "conn /cam0 sensor_msgs/Image 060021388200f6f0f447d0fcd9c64743",
                           "conn /cam0/compressed sensor_msgs/CompressedImage 8f7a12909da2c9d3332d540a0977563f",
                           "conn /rtk sensor_msgs/NavSatFix 2d3a8cd499b9b4a0249fb98fd05cfa48",
                           "conn /velodyne_packets velodyne_msgs/VelodyneScan 50804fc9533a0e579e6322c04ae70566"}) {
    EXPECT_NE(out.find(conn), std::string::npos) << conn << "\n" << out;
  }
  // Decoded by Debian's python message classes (and dynamic ones from our definitions).
  for (const char* line : {"imu /imu 1700000000015000000 0.3 0.2 0.3 0 0 1\n",  // odd sample written in g
                           "imu /imu 1700000000010000000 0.2 0.2 0.3 0 0 9.80665\n",
                           "pc2 /os_cloud_node/points 1700000000001000000 64 1 48 x:0:7,y:4:7,z:8:7,intensity:16:7,"
                           "t:20:6,reflectivity:24:4,ring:26:4,ambient:28:4,range:32:6\n",
                           "livox /livox/lidar 1700000000002000000 1700000000002000000 64 64 63000 31.5 -1 2 63 15\n",
                           "livox /livox2/lidar 1700000000002500000 1700000000002500000 64 64",
                           "img /cam0 1700000000003000000 72 54 mono8 72 27216\n",
                           "cimg /cam0/compressed 1700000000004000000 mono8; jpeg compressed mono8",
                           "cimg /cam1/compressed 1700000000004500000 mono8; png compressed mono8",
                           "fix /rtk 1700000000005000000 22.500000000 113.900000000 40.2500 2\n",
                           "velo /velodyne_packets 1700000000006000000 1 1700000000006000000 1206\n"}) {
    EXPECT_NE(out.find(line), std::string::npos) << line << "\n" << out;
  }
  ASSERT_EQ(run_command("/usr/bin/rosbag info " + path.string(), out), 0) << out;
  const auto messages = out.find("messages:");
  ASSERT_NE(messages, std::string::npos) << out;
  EXPECT_EQ(std::stoi(out.substr(messages + 9)), 18) << out;
  EXPECT_NE(out.find("livox_ros_driver/CustomMsg"), std::string::npos) << out;
  if (GetParam() != Compression::kNone) {
    EXPECT_NE(out.find(GetParam() == Compression::kBz2 ? "bz2" : "lz4"), std::string::npos) << out;
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, BagWriterTest,
                         ::testing::Values(Compression::kNone, Compression::kBz2, Compression::kLz4));

TEST(BagWriter, UnwritablePathAndBadStampAreErrors) {
  test::expect_error([] { BagWriter w("/nonexistent-dir/a.bag"); }, ErrorCode::kIo, "cannot create bag");
  BagWriter w(temp_dir("w") / "a.bag");
  const std::vector<std::uint8_t> bytes;
  test::expect_error([&] { w.write_raw("/x", 0, msg::kImu, bytes); }, ErrorCode::kBadData, "must be positive");
}

}  // namespace
}  // namespace hylivo::io
