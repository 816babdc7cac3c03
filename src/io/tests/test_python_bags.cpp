// Bags written by Debian's own ROS1 bag tools (python rosbag): IMU in g, a
// livox_ros_driver/CustomMsg connection with its real md5 and definition, and
// JPEG/PNG compressed images, in uncompressed, bz2 and lz4 chunk modes.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <hylivo/io/bag_reader.hpp>
#include <hylivo/io/message_types.hpp>
#include <hylivo/io/sensor_stream.hpp>

#include "test_util.hpp"

namespace hylivo::io {
namespace {

constexpr TimeNs kT0 = 1'700'000'000LL * kNsPerSec;

cv::Mat gradient() {
  cv::Mat m(48, 64, CV_8UC1);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) m.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(4 * c);
  return m;
}

std::filesystem::path write_python_bag(const std::string& mode) {
  const auto dir = test::temp_dir(mode);
  test::write_text(dir / "CustomMsg.def", msg::kLivoxCustom.definition);
  std::vector<std::uint8_t> buf;
  cv::imencode(".jpg", gradient(), buf);
  test::write_text(dir / "img.jpg", std::string(buf.begin(), buf.end()));
  cv::imencode(".png", gradient(), buf);
  test::write_text(dir / "img.png", std::string(buf.begin(), buf.end()));
  const auto bag = dir / "python.bag";
  std::string out;
  const std::string cmd = std::string("/usr/bin/python3 ") + HYLIVO_SOURCE_DIR + "/src/io/tests/bag_tool.py write " +
                          bag.string() + " " + mode + " " + (dir / "CustomMsg.def").string() + " " +
                          (dir / "img.jpg").string() + " " + (dir / "img.png").string();
  EXPECT_EQ(test::run_command(cmd, out), 0) << out;
  return bag;
}

class PythonBag : public ::testing::TestWithParam<std::string> {};

TEST_P(PythonBag, SensorStreamDecodesEveryValue) {
  const auto bag = write_python_bag(GetParam());
  {
    BagReader reader(bag);
    bool livox = false;
    for (const auto& c : reader.connections()) {
      if (c.topic == "/livox/lidar") {
        livox = true;
        EXPECT_EQ(c.datatype, "livox_ros_driver/CustomMsg");
        EXPECT_EQ(c.md5, "e4d6829bdfe657cb6c21a746c86b21a6");  // computed by genpy from our definition
      }
    }
    EXPECT_TRUE(livox);
    EXPECT_FALSE(reader.recovered());
  }
  SensorConfig s;
  s.topics = {"/livox/imu", "/livox/lidar", "/left_camera/image/compressed"};
  s.imu.accel_unit = AccelUnit::kG;
  s.camera.width = 64;
  s.camera.height = 48;
  SensorStream stream({bag}, s);
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
  std::vector<ImageFrame> images;
  SensorMessage m;
  while (stream.next(m)) {
    if (auto* i = std::get_if<ImuSample>(&m)) imu.push_back(*i);
    if (auto* l = std::get_if<LidarScan>(&m)) scans.push_back(*l);
    if (auto* f = std::get_if<ImageFrame>(&m)) images.push_back(*f);
  }
  ASSERT_EQ(imu.size(), 20U);
  for (int i = 0; i < 20; ++i) {
    const auto& x = imu[static_cast<std::size_t>(i)];
    EXPECT_EQ(x.stamp, kT0 + i * 5'000'000);
    EXPECT_NEAR(x.gyro.x(), 0.01 * i, 1e-12);
    EXPECT_NEAR(x.gyro.y(), -0.02, 1e-12);
    EXPECT_NEAR(x.accel.y(), 0.1 * i * 9.80665, 1e-9);
    EXPECT_NEAR(x.accel.z(), 9.80665, 1e-12);
  }
  ASSERT_EQ(scans.size(), 2U);
  for (int k = 0; k < 2; ++k) {
    const auto& scan = scans[static_cast<std::size_t>(k)];
    EXPECT_EQ(scan.stamp, kT0 + k * 100'000'000);
    ASSERT_EQ(scan.points.size(), 100U);
    for (int i = 0; i < 100; ++i) {
      const auto& p = scan.points[static_cast<std::size_t>(i)];
      EXPECT_EQ(p.offset_ns, i * 1000);
      EXPECT_FLOAT_EQ(p.x, 1.0F + static_cast<float>(i));
      EXPECT_FLOAT_EQ(p.y, -0.5F * static_cast<float>(i));
      EXPECT_FLOAT_EQ(p.z, 0.25F);
      EXPECT_FLOAT_EQ(p.intensity, static_cast<float>(i));
      EXPECT_EQ(p.ring, i % 6);
    }
  }
  ASSERT_EQ(images.size(), 2U);
  EXPECT_EQ(images[0].stamp, kT0 + 50'000'000);
  EXPECT_LE(cv::norm(images[0].image, gradient(), cv::NORM_INF), 8.0);  // JPEG
  EXPECT_EQ(cv::norm(images[1].image, gradient(), cv::NORM_INF), 0.0);  // PNG
  EXPECT_TRUE(stream.warnings().empty());
}

INSTANTIATE_TEST_SUITE_P(Modes, PythonBag, ::testing::Values("none", "bz2", "lz4"));

}  // namespace
}  // namespace hylivo::io
