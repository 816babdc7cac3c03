// Every bad-input case of issue 2: one line naming the problem and the fix,
// its ErrorCode, never a crash or a hang.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <hylivo/io/sensor_stream.hpp>

#include "stream_fixture.hpp"
#include "test_util.hpp"

namespace hylivo::io {
namespace {

using test::expect_error;
using test::kT0;

std::size_t drain(SensorStream& s) {
  std::size_t n = 0;
  SensorMessage m;
  while (s.next(m)) {
    ++n;
    if (const auto* i = std::get_if<ImuSample>(&m)) {
      // whatever survives damage must be exact
      const int k = static_cast<int>((i->stamp - kT0) / 5'000'000);
      EXPECT_TRUE(i->gyro.isApprox(test::imu_at(k).gyro)) << k;
    }
  }
  return n;
}

bool has_warning(const SensorStream& s, const std::string& needle) {
  for (const auto& w : s.warnings())
    if (w.find(needle) != std::string::npos) return true;
  return false;
}

std::string all_warnings(const SensorStream& s) {
  std::string out;
  for (const auto& w : s.warnings()) out += w + "\n";
  return out;
}

TEST(BadInput, MissingFileAndNotABag) {
  const auto dir = test::temp_dir("b");
  expect_error([&] { SensorStream s({dir / "nope.bag"}, test::recording_sensors()); }, ErrorCode::kFileNotFound,
               "not found");
  test::write_text(dir / "text.bag", "hello, I am not a bag\n");
  expect_error([&] { SensorStream s({dir / "text.bag"}, test::recording_sensors()); }, ErrorCode::kBadBag,
               "is not a ROS1 bag");
  test::write_text(dir / "v12.bag", "#ROSBAG V1.2\nxxxx");
  expect_error([&] { SensorStream s({dir / "v12.bag"}, test::recording_sensors()); }, ErrorCode::kBadBag,
               "only ROS1 bag v2.0");
  test::write_text(dir / "magic_only.bag", "#ROSBAG V2.0\n");
  expect_error([&] { SensorStream s({dir / "magic_only.bag"}, test::recording_sensors()); }, ErrorCode::kBadBag,
               "unreadable");
}

TEST(BadInput, TruncatedBagIsReadUpToTheDamage) {
  const auto dir = test::temp_dir("b");
  for (const Compression c : {Compression::kNone, Compression::kBz2, Compression::kLz4}) {
    const auto bag = dir / "cut.bag";
    test::write_recording(bag, c);
    std::filesystem::resize_file(bag, std::filesystem::file_size(bag) * 6 / 10);
    SensorStream s({bag}, test::recording_sensors());
    const std::size_t n = drain(s);
    EXPECT_GT(n, 50U);
    EXPECT_LT(n, 230U);
    EXPECT_TRUE(has_warning(s, "index unusable")) << all_warnings(s);
    EXPECT_TRUE(has_warning(s, "damaged at byte")) << all_warnings(s);
  }
}

TEST(BadInput, CorruptChunkStopsWithAWarning) {
  const auto dir = test::temp_dir("b");
  const auto bag = dir / "corrupt.bag";
  test::write_recording(bag, Compression::kBz2);
  {
    std::fstream f(bag, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(std::filesystem::file_size(bag) / 2));
    const char junk[16] = {'j', 'u', 'n', 'k', 'j', 'u', 'n', 'k', 'j', 'u', 'n', 'k', 'j', 'u', 'n', 'k'};
    f.write(junk, sizeof junk);
  }
  SensorStream s({bag}, test::recording_sensors());
  const std::size_t n = drain(s);
  EXPECT_GT(n, 0U);
  EXPECT_LT(n, 230U);
  EXPECT_TRUE(has_warning(s, "damaged")) << all_warnings(s);
}

TEST(BadInput, TopicMissingWrongOrUnsupported) {
  const auto dir = test::temp_dir("b");
  const auto bag = dir / "rec.bag";
  {
    test::write_recording(bag, Compression::kNone, {0.2, 0});
  }
  SensorConfig s = test::recording_sensors();
  s.topics.imu = "/alphasense/imu";
  expect_error([&] { SensorStream st({bag}, s); }, ErrorCode::kTopic,
               "topic '/alphasense/imu' (sensors.topics.imu) is not in the bag(s); topics present: /cam0 "
               "(sensor_msgs/Image), /imu (sensor_msgs/Imu), /os_cloud_node/points (sensor_msgs/PointCloud2)");
  s.topics.imu = "/cam0";
  expect_error([&] { SensorStream st({bag}, s); }, ErrorCode::kTopic, "should be an IMU");
  const auto other = dir / "other.bag";
  {
    BagWriter w(other);
    const std::vector<std::uint8_t> text{3, 0, 0, 0, 'a', 'b', 'c'};
    w.write_raw("/lidar", kT0, "std_msgs/String", "992ce8a1687cec8c8bd883ec73ca41d1", "string data\n", text);
    w.write_imu("/imu", test::imu_at(0));
    ImuSample imu = test::imu_at(1);
    w.write_raw("/imu_old", kT0, "sensor_msgs/Imu", "0123456789abcdef0123456789abcdef", "float64 x\n",
                serialize_imu({}, imu));
  }
  s = test::recording_sensors();
  s.topics.lidar = "/lidar";
  s.topics.camera = "";
  expect_error([&] { SensorStream st({other}, s); }, ErrorCode::kUnsupported, "std_msgs/String, which hylivo cannot decode");
  s.topics.lidar = "/os_cloud_node/points";
  s.topics.imu = "/imu_old";
  expect_error([&] { SensorStream st({bag, other}, s); }, ErrorCode::kUnsupported, "a different message definition");
}

/// Writes IMU + one cloud per `clouds` entry (+ optional extra IMU writes).
std::filesystem::path bag_with(const std::string& name, const std::vector<std::vector<LidarPoint>>& clouds,
                               const CloudLayout& layout = ouster_layout(),
                               const std::function<void(BagWriter&)>& extra = {}) {
  const auto path = test::temp_dir(name) / "b.bag";
  BagWriter w(path);
  for (int i = 0; i < 40; ++i) w.write_imu("/imu", test::imu_at(i));
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    w.write_pointcloud2("/os_cloud_node/points", kT0 + static_cast<TimeNs>(k) * 50'000'000 + 1, clouds[k], "lidar",
                        layout);
  }
  if (extra) extra(w);
  w.close();
  return path;
}

SensorConfig lio_sensors() {
  SensorConfig s = test::recording_sensors();
  s.topics.camera = "";
  return s;
}

TEST(BadInput, PointCloudWithoutNeededFields) {
  const CloudLayout no_xyz{{{"range", PointDatatype::kFloat32, PointAttribute::kX},
                            {"intensity", PointDatatype::kFloat32, PointAttribute::kIntensity}}};
  SensorStream s({bag_with("f", {test::cloud_at(0)}, no_xyz)}, lio_sensors());
  expect_error([&] { drain(s); }, ErrorCode::kMissingField, "it has: range, intensity");
}

TEST(BadInput, NanPointsAreDroppedAndCounted) {
  auto cloud = test::cloud_at(0);
  cloud[2].x = std::numeric_limits<float>::quiet_NaN();
  cloud[9].y = -std::numeric_limits<float>::infinity();
  SensorStream s({bag_with("n", {cloud})}, lio_sensors());
  EXPECT_EQ(drain(s), 41U);
  EXPECT_EQ(s.counts().nonfinite_points, 2U);
  EXPECT_TRUE(has_warning(s, "NaN/Inf LiDAR points dropped (2 in the scan")) << all_warnings(s);
}

TEST(BadInput, NanImuSamplesAreSkipped) {
  const auto bag = bag_with("ni", {test::cloud_at(0)}, ouster_layout(), [](BagWriter& w) {
    ImuSample bad = test::imu_at(40);
    bad.accel.x() = std::numeric_limits<double>::quiet_NaN();
    w.write_imu("/imu", bad);
    w.write_imu("/imu", test::imu_at(41));
  });
  SensorStream s({bag}, lio_sensors());
  EXPECT_EQ(drain(s), 42U);
  EXPECT_TRUE(has_warning(s, "NaN/Inf angular velocity or acceleration")) << all_warnings(s);
  SensorStream strict({bag}, lio_sensors(), StreamOptions{0, 0, true, true});
  expect_error([&] { drain(strict); }, ErrorCode::kNonFinite, "NaN/Inf");
}

TEST(BadInput, EmptyScansAreSkipped) {
  const auto bag = bag_with("e", {test::cloud_at(0), {}, test::cloud_at(2)});
  SensorStream s({bag}, lio_sensors());
  EXPECT_EQ(drain(s), 42U);
  EXPECT_TRUE(has_warning(s, "empty LiDAR scan on '/os_cloud_node/points'")) << all_warnings(s);
  SensorStream strict({bag}, lio_sensors(), StreamOptions{0, 0, true, true});
  expect_error([&] { drain(strict); }, ErrorCode::kEmptyScan, "empty LiDAR scan");
}

TEST(BadInput, TimeBackwardsDuplicatesAndJumps) {
  const auto back = bag_with("t", {test::cloud_at(0)}, ouster_layout(), [](BagWriter& w) {
    // received last, but its header stamp is far behind
    w.write_raw("/imu", test::imu_at(45).stamp, msg::kImu, serialize_imu({0, test::imu_at(10).stamp, "imu"}, test::imu_at(10)));
  });
  SensorStream s({back}, lio_sensors());
  EXPECT_EQ(drain(s), 41U);
  EXPECT_TRUE(has_warning(s, "time goes backwards on '/imu'")) << all_warnings(s);
  SensorStream strict({back}, lio_sensors(), StreamOptions{0, 0, true, true});
  expect_error([&] { drain(strict); }, ErrorCode::kTimeOrder, "time goes backwards on '/imu'");

  const auto dup = bag_with("d", {test::cloud_at(0)}, ouster_layout(), [](BagWriter& w) {
    ImuSample again = test::imu_at(39);
    w.write_imu("/imu", again);
  });
  SensorStream sd({dup}, lio_sensors());
  EXPECT_EQ(drain(sd), 41U);
  EXPECT_TRUE(has_warning(sd, "duplicated message on '/imu'")) << all_warnings(sd);
  SensorStream sds({dup}, lio_sensors(), StreamOptions{0, 0, true, true});
  expect_error([&] { drain(sds); }, ErrorCode::kTimeOrder, "duplicated message on '/imu'");

  const auto jump = bag_with("j", {test::cloud_at(0)}, ouster_layout(), [](BagWriter& w) {
    w.write_imu("/imu", test::imu_at(1000));  // 4.8 s later
  });
  SensorStream sj({jump}, lio_sensors());
  EXPECT_EQ(drain(sj), 42U);
  EXPECT_TRUE(has_warning(sj, "time jumps by 4.805 s on '/imu'")) << all_warnings(sj);
  SensorStream sjs({jump}, lio_sensors(), StreamOptions{0, 0, true, true});
  expect_error([&] { drain(sjs); }, ErrorCode::kTimeOrder, "time jumps");
}

TEST(BadInput, ImagesOfUnexpectedSizeOrEncoding) {
  const auto dir = test::temp_dir("i");
  const auto bag = dir / "rec.bag";
  test::write_recording(bag, Compression::kNone, {0.2, 0});
  SensorConfig s = test::recording_sensors();
  s.camera.width = 64;
  SensorStream st({bag}, s);
  expect_error([&] { drain(st); }, ErrorCode::kImageSize, "is 40x30 but sensors.camera.width/height say 64x30");
  const auto yuv = dir / "yuv.bag";
  {
    BagWriter w(yuv);
    w.write_imu("/imu", test::imu_at(0));
    w.write_pointcloud2("/os_cloud_node/points", kT0 + 1, test::cloud_at(0));
    w.write_image("/cam0", kT0 + 2, cv::Mat(30, 40, CV_8UC1, cv::Scalar(1)), "camera", "yuv422");
  }
  SensorStream sy({yuv}, test::recording_sensors());
  expect_error([&] { drain(sy); }, ErrorCode::kUnsupported, "encoding 'yuv422' is not supported");
}

TEST(BadInput, SkipBeyondTheRecordingIsAConfigError) {
  const auto bag = test::temp_dir("k") / "rec.bag";
  test::write_recording(bag, Compression::kNone, {0.2, 0});
  expect_error([&] { SensorStream s({bag}, test::recording_sensors(), StreamOptions{65.0}); }, ErrorCode::kConfig,
               "skips the whole recording");
}

}  // namespace
}  // namespace hylivo::io
