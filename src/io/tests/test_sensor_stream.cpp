#include <gtest/gtest.h>

#include <hylivo/io/sensor_stream.hpp>

#include "stream_fixture.hpp"
#include "test_util.hpp"

namespace hylivo::io {
namespace {

using test::kT0;

struct Collected {
  std::vector<ImuSample> imu;
  std::vector<LidarScan> lidar;
  std::vector<ImageFrame> camera;
  std::vector<TimeNs> order;  ///< stamps in delivery order (approximate receive order)
};

Collected collect(SensorStream& s) {
  Collected c;
  SensorMessage m;
  while (s.next(m)) {
    if (const auto* i = std::get_if<ImuSample>(&m)) c.imu.push_back(*i);
    if (const auto* l = std::get_if<LidarScan>(&m)) c.lidar.push_back(*l);
    if (const auto* f = std::get_if<ImageFrame>(&m)) c.camera.push_back(*f);
  }
  return c;
}

class StreamCompression : public ::testing::TestWithParam<Compression> {};

TEST_P(StreamCompression, DecodesEveryValueInOrder) {
  const auto bag = test::temp_dir("s") / "rec.bag";
  test::write_recording(bag, GetParam());
  SensorStream stream({bag}, test::recording_sensors());
  EXPECT_EQ(stream.start_time(), kT0);
  const Collected c = collect(stream);
  ASSERT_EQ(c.imu.size(), 200U);
  ASSERT_EQ(c.lidar.size(), 10U);
  ASSERT_EQ(c.camera.size(), 20U);
  for (int i = 0; i < 200; ++i) {
    const ImuSample want = test::imu_at(i);
    EXPECT_EQ(c.imu[static_cast<std::size_t>(i)].stamp, want.stamp);
    EXPECT_TRUE(c.imu[static_cast<std::size_t>(i)].gyro.isApprox(want.gyro));
    EXPECT_TRUE(c.imu[static_cast<std::size_t>(i)].accel.isApprox(want.accel));
  }
  for (int k = 0; k < 10; ++k) {
    const auto& scan = c.lidar[static_cast<std::size_t>(k)];
    EXPECT_EQ(scan.stamp, kT0 + k * 100'000'000LL + 1'000'000);
    const auto want = test::cloud_at(k);
    ASSERT_EQ(scan.points.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) {
      EXPECT_FLOAT_EQ(scan.points[i].x, want[i].x);
      EXPECT_EQ(scan.points[i].offset_ns, want[i].offset_ns);
      EXPECT_EQ(scan.points[i].ring, want[i].ring);
      EXPECT_FLOAT_EQ(scan.points[i].intensity, want[i].intensity);
    }
  }
  for (int k = 0; k < 20; ++k) {
    EXPECT_EQ(c.camera[static_cast<std::size_t>(k)].stamp, kT0 + k * 50'000'000LL + 2'000'000);
    EXPECT_EQ(c.camera[static_cast<std::size_t>(k)].image.at<std::uint8_t>(3, 4), 10 + k);
  }
  EXPECT_TRUE(stream.warnings().empty()) << (stream.warnings().empty() ? "" : stream.warnings().front());
}

INSTANTIATE_TEST_SUITE_P(Modes, StreamCompression,
                         ::testing::Values(Compression::kNone, Compression::kBz2, Compression::kLz4));

TEST(SensorStream, ReceiveTimeOrderAcrossTopics) {
  const auto bag = test::temp_dir("s") / "rec.bag";
  test::write_recording(bag, Compression::kNone);
  SensorStream stream({bag}, test::recording_sensors());
  SensorMessage m;
  TimeNs last = 0;
  while (stream.next(m)) {
    const TimeNs t = std::visit([](const auto& v) { return v.stamp; }, m);
    EXPECT_GE(t, last);  // stamps equal receive times in this recording
    last = t;
  }
}

TEST(SensorStream, OffsetsUnitsSkipDurationAndNoCamera) {
  const auto bag = test::temp_dir("s") / "rec.bag";
  test::write_recording(bag, Compression::kLz4);
  SensorConfig sensors = test::recording_sensors();
  sensors.imu.accel_unit = AccelUnit::kG;
  sensors.imu.time_offset_s = 0.001;
  sensors.lidar.time_offset_s = -0.002;
  sensors.camera.time_offset_s = 0.1;
  SensorStream stream({bag}, sensors, StreamOptions{0.5, 0.2, false});
  EXPECT_EQ(stream.start_time(), kT0 + 500'000'000);
  const Collected c = collect(stream);
  EXPECT_TRUE(c.camera.empty());
  ASSERT_EQ(c.imu.size(), 41U);  // 0.5 s .. 0.7 s inclusive at 200 Hz
  EXPECT_EQ(c.imu.front().stamp, kT0 + 500'000'000 + 1'000'000);
  EXPECT_NEAR(c.imu.front().accel.z(), 9.81 * 9.80665, 1e-9);
  ASSERT_EQ(c.lidar.size(), 2U);
  EXPECT_EQ(c.lidar.front().stamp, kT0 + 500'000'000 + 1'000'000 - 2'000'000);
  EXPECT_EQ(stream.counts().imu, 41U);
}

TEST(SensorStream, SeveralBagsPlayInSequence) {
  const auto dir = test::temp_dir("s");
  test::write_recording(dir / "a.bag", Compression::kBz2, {0.5, 0});
  test::write_recording(dir / "b.bag", Compression::kNone, {0.5, 100});
  SensorStream stream({dir / "a.bag", dir / "b.bag"}, test::recording_sensors());
  const Collected c = collect(stream);
  ASSERT_EQ(c.imu.size(), 200U);
  for (std::size_t i = 1; i < c.imu.size(); ++i) EXPECT_EQ(c.imu[i].stamp - c.imu[i - 1].stamp, 5'000'000);
  EXPECT_EQ(c.lidar.size(), 10U);
  EXPECT_EQ(stream.end_time(), test::imu_at(199).stamp);
}

}  // namespace
}  // namespace hylivo::io
