#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <hylivo/io/decoders.hpp>
#include <hylivo/io/ros_serialize.hpp>

#include "test_util.hpp"

namespace hylivo::io {
namespace {

using test::expect_error;

constexpr TimeNs kStamp = 1'700'000'000LL * kNsPerSec + 250'000'000;
const RosHeader kHeader{7, kStamp, "frame"};

std::vector<LidarPoint> sample_points() {
  std::vector<LidarPoint> pts;
  for (int i = 0; i < 12; ++i) {
    pts.push_back({1.0F + static_cast<float>(i), -2.0F * static_cast<float>(i), 0.5F, static_cast<float>(10 * i),
                   i * 1'000'000, static_cast<std::uint16_t>(i % 4)});
  }
  return pts;
}

void expect_points_equal(const std::vector<LidarPoint>& want, const LidarScan& got, bool ring = true,
                         std::int32_t time_tol_ns = 0) {
  ASSERT_EQ(got.points.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_FLOAT_EQ(got.points[i].x, want[i].x) << i;
    EXPECT_FLOAT_EQ(got.points[i].y, want[i].y) << i;
    EXPECT_FLOAT_EQ(got.points[i].z, want[i].z) << i;
    EXPECT_FLOAT_EQ(got.points[i].intensity, want[i].intensity) << i;
    EXPECT_NEAR(got.points[i].offset_ns, want[i].offset_ns, time_tol_ns) << i;
    if (ring) {
      EXPECT_EQ(got.points[i].ring, want[i].ring) << i;
    }
  }
}

TEST(DecodeImu, RoundTripAndUnits) {
  ImuSample s{kStamp, {0.1, -0.2, 0.3}, {1.0, 2.0, -9.8}};
  const Bytes b = serialize_imu(kHeader, s);
  ImuSample out;
  decode_imu(b, 1.0, out);
  EXPECT_EQ(out.stamp, kStamp);
  EXPECT_TRUE(out.gyro.isApprox(s.gyro));
  EXPECT_TRUE(out.accel.isApprox(s.accel));
  decode_imu(serialize_imu(kHeader, s, 1.0 / 9.80665), 9.80665, out);  // IMU reporting g
  EXPECT_NEAR((out.accel - s.accel).norm(), 0.0, 1e-12);
}

TEST(DecodeImu, NanAndTruncationAreErrors) {
  ImuSample s{kStamp, {std::numeric_limits<double>::quiet_NaN(), 0, 0}, {0, 0, 9.8}};
  ImuSample out;
  expect_error([&] { decode_imu(serialize_imu(kHeader, s), 1.0, out); }, ErrorCode::kNonFinite, "NaN/Inf");
  Bytes b = serialize_imu(kHeader, ImuSample{});
  b.resize(b.size() - 1);
  expect_error([&] { decode_imu(b, 1.0, out); }, ErrorCode::kBadData, "truncated");
}

struct LayoutCase {
  const char* name;
  CloudLayout layout;
  bool ring;
  std::int32_t time_tol_ns;
};


TEST(DecodePointCloud2, EveryDriverLayoutByNameAndType) {
  const std::vector<LayoutCase> cases = {{"ouster u16 ring", ouster_layout(false), true, 0},
                                         {"ouster u8 ring", ouster_layout(true), true, 0},
                                         {"velodyne f32 seconds", velodyne_layout(), true, 100},
                                         {"hesai f64 absolute", hesai_layout(), true, 300},
                                         {"livox offset_time", livox_pointcloud2_layout(), true, 0}};
  const auto pts = sample_points();
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    LidarScan scan;
    DecodeStats stats;
    decode_pointcloud2(serialize_pointcloud2(kHeader, pts, c.layout), LidarCalibration{}, scan, stats);
    EXPECT_EQ(scan.stamp, kStamp);
    expect_points_equal(pts, scan, c.ring, c.time_tol_ns);
  }
}

TEST(DecodePointCloud2, OrganisedCloudDropsNoReturnAndNonFinite) {
  auto pts = sample_points();
  pts[3].x = std::numeric_limits<float>::quiet_NaN();
  pts[5].z = std::numeric_limits<float>::infinity();
  pts[7] = LidarPoint{};
  auto layout = ouster_layout();
  layout.height = 3;
  LidarScan scan;
  DecodeStats stats;
  decode_pointcloud2(serialize_pointcloud2(kHeader, pts, layout), LidarCalibration{}, scan, stats);
  EXPECT_EQ(stats.nonfinite, 2U);
  EXPECT_EQ(stats.no_return, 1U);
  ASSERT_EQ(scan.points.size(), 9U);
  EXPECT_FLOAT_EQ(scan.points[3].x, pts[4].x);
}

TEST(DecodePointCloud2, NegativeRelativeTimesMoveTheStampToTheEarliestPoint) {
  auto pts = sample_points();
  for (auto& p : pts) p.offset_ns -= 50'000'000;  // driver stamping the sweep's middle
  LidarScan scan;
  DecodeStats stats;
  decode_pointcloud2(serialize_pointcloud2(kHeader, pts, velodyne_layout()), LidarCalibration{}, scan, stats);
  EXPECT_NEAR(static_cast<double>(scan.stamp - kStamp), -50e6, 100);
  EXPECT_NEAR(scan.points.front().offset_ns, 0, 100);
  EXPECT_NEAR(scan.points.back().offset_ns, 11'000'000, 100);
}

TEST(DecodePointCloud2, ConfiguredTimeFieldUnitAndReference) {
  auto layout = velodyne_layout();
  layout.fields.back().name = "stamp_us";
  layout.fields.back().datatype = PointDatatype::kFloat64;
  layout.time_per_ns = 1e-3;  // microseconds
  const auto pts = sample_points();
  LidarCalibration calib;
  calib.time_field = "stamp_us";
  calib.time_unit = PointTimeUnit::kMicroseconds;
  calib.time_reference = PointTimeReference::kRelative;
  LidarScan scan;
  DecodeStats stats;
  decode_pointcloud2(serialize_pointcloud2(kHeader, pts, layout), calib, scan, stats);
  expect_points_equal(pts, scan, true, 1);
  calib.time_field = "t";
  expect_error([&] { decode_pointcloud2(serialize_pointcloud2(kHeader, pts, layout), calib, scan, stats); },
               ErrorCode::kMissingField, "no per-point time field 't'");
}

TEST(DecodePointCloud2, BigEndianCloud) {
  const CloudLayout layout{{{"x", PointDatatype::kFloat32, PointAttribute::kX},
                            {"y", PointDatatype::kFloat32, PointAttribute::kY},
                            {"z", PointDatatype::kFloat32, PointAttribute::kZ},
                            {"ring", PointDatatype::kUint16, PointAttribute::kRing}}};
  const auto pts = sample_points();
  Bytes b = serialize_pointcloud2(kHeader, pts, layout);
  // Flip to big endian: the is_bigendian flag and every value's byte order.
  const std::size_t data = b.size() - 1 - pts.size() * 14;
  b[data - 13] = 1;  // is_bigendian precedes point_step, row_step, data length (3 x uint32)
  for (std::size_t i = 0; i < pts.size(); ++i) {
    std::uint8_t* p = b.data() + data + i * 14;
    for (int k = 0; k < 3; ++k) std::reverse(p + 4 * k, p + 4 * k + 4);
    std::reverse(p + 12, p + 14);
  }
  LidarScan scan;
  DecodeStats stats;
  decode_pointcloud2(b, LidarCalibration{}, scan, stats);
  ASSERT_EQ(scan.points.size(), pts.size());
  EXPECT_FLOAT_EQ(scan.points[5].y, pts[5].y);
  EXPECT_EQ(scan.points[3].ring, 3);
}

TEST(DecodePointCloud2, MissingFieldsAndBadSizesAreErrors) {
  const CloudLayout no_z{{{"x", PointDatatype::kFloat32, PointAttribute::kX},
                          {"y", PointDatatype::kFloat32, PointAttribute::kY},
                          {"intensity", PointDatatype::kFloat32, PointAttribute::kIntensity}}};
  LidarScan scan;
  DecodeStats stats;
  const auto pts = sample_points();
  expect_error([&] { decode_pointcloud2(serialize_pointcloud2(kHeader, pts, no_z), {}, scan, stats); },
               ErrorCode::kMissingField, "it has: x, y, intensity");
  Bytes b = serialize_pointcloud2(kHeader, pts, ouster_layout());
  b.resize(b.size() - 100);
  expect_error([&] { decode_pointcloud2(b, {}, scan, stats); }, ErrorCode::kBadData, "malformed");
}

TEST(DecodeLivox, CustomMsgValues) {
  const auto pts = sample_points();
  LidarScan scan;
  DecodeStats stats;
  decode_livox_custom(serialize_livox_custom(kHeader, pts), scan, stats);
  EXPECT_EQ(scan.stamp, kStamp);
  expect_points_equal(pts, scan);
  Bytes b = serialize_livox_custom(kHeader, pts);
  b.resize(b.size() - 5);
  expect_error([&] { decode_livox_custom(b, scan, stats); }, ErrorCode::kBadData, "does not fit");
}

TEST(DecodeVelodyne, Vlp16GeometryAndFiringTimes) {
  std::array<Vlp16Block, 12> blocks{};
  for (int b = 0; b < 12; ++b) {
    blocks[static_cast<std::size_t>(b)].azimuth_centideg = static_cast<std::uint16_t>(9000 + 40 * b);
    for (int k = 0; k < 32; ++k) {
      blocks[static_cast<std::size_t>(b)].distance_2mm[static_cast<std::size_t>(k)] = 5000;  // 10 m
      blocks[static_cast<std::size_t>(b)].intensity[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(k);
    }
  }
  blocks[11].distance_2mm[31] = 0;  // no return
  const TimeNs packet_time = kStamp + 1'000'000;
  const std::vector<VelodynePacket> packets{make_vlp16_packet(packet_time, blocks, 42)};
  LidarScan scan;
  DecodeStats stats;
  decode_velodyne_scan(serialize_velodyne_scan(kHeader, packets), scan, stats);
  ASSERT_EQ(scan.points.size(), 12U * 32U - 1U);
  EXPECT_EQ(stats.no_return, 1U);
  EXPECT_EQ(scan.stamp, kStamp);  // header stamp; offsets from it (>= 0)
  // Block 0, laser 0: azimuth 90 deg (pointing along -y), vertical -15 deg.
  const LidarPoint& p0 = scan.points[0];
  EXPECT_NEAR(p0.x, 0.0, 1e-4);
  EXPECT_NEAR(p0.y, -10.0 * std::cos(15.0 * M_PI / 180.0), 1e-4);
  EXPECT_NEAR(p0.z, -10.0 * std::sin(15.0 * M_PI / 180.0), 1e-4);
  EXPECT_EQ(p0.ring, 0);
  EXPECT_EQ(p0.offset_ns, 1'000'000);  // the packet's first firing
  // Block 0, second firing sequence, laser 1 (+1 deg, ring 8): 55.296 + 2.304 us,
  // azimuth interpolated by (55.296 + 2.304) / 110.592 of the 0.4 deg block step.
  const LidarPoint& p = scan.points[17];
  EXPECT_EQ(p.ring, 8);
  EXPECT_EQ(p.offset_ns, 1'057'600);
  const double az = (90.0 + 0.4 * 57.6 / 110.592) * M_PI / 180.0;
  EXPECT_NEAR(std::atan2(-p.y, p.x), az, 1e-5);
  EXPECT_NEAR(p.z, 10.0 * std::sin(M_PI / 180.0), 1e-4);
  EXPECT_FLOAT_EQ(p.intensity, 17.0F);
  // Block 11: 11 x 110.592 us after the first firing.
  EXPECT_EQ(scan.points[11 * 32].offset_ns, 2'216'512);
  Bytes b = serialize_velodyne_scan(kHeader, packets);
  b.resize(b.size() - 1);
  expect_error([&] { decode_velodyne_scan(b, scan, stats); }, ErrorCode::kBadData, "does not fit");
}

TEST(DecodeImage, AllRawEncodings) {
  cv::Mat bgr(5, 7, CV_8UC3);
  cv::randu(bgr, 0, 255);
  ImageFrame f;
  decode_image(serialize_image(kHeader, bgr), f);
  EXPECT_EQ(f.stamp, kStamp);
  EXPECT_EQ(cv::norm(f.image, bgr, cv::NORM_INF), 0.0);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  decode_image(serialize_image(kHeader, rgb, "rgb8"), f);
  EXPECT_EQ(cv::norm(f.image, bgr, cv::NORM_INF), 0.0);
  cv::Mat bgra, rgba;
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  decode_image(serialize_image(kHeader, bgra, "bgra8"), f);
  EXPECT_EQ(cv::norm(f.image, bgr, cv::NORM_INF), 0.0);
  decode_image(serialize_image(kHeader, rgba, "rgba8"), f);
  EXPECT_EQ(cv::norm(f.image, bgr, cv::NORM_INF), 0.0);
  cv::Mat mono16(4, 6, CV_16UC1, cv::Scalar(0x1234));
  decode_image(serialize_image(kHeader, mono16), f);
  ASSERT_EQ(f.image.type(), CV_8UC1);
  EXPECT_EQ(f.image.at<std::uint8_t>(2, 3), 0x12);
  // A row padding (step > width) is honoured.
  cv::Mat wide(3, 8, CV_8UC1);
  cv::randu(wide, 0, 255);
  Bytes b = serialize_image(kHeader, wide);
  decode_image(b, f);
  EXPECT_EQ(cv::norm(f.image, wide, cv::NORM_INF), 0.0);
}

TEST(DecodeImage, UnsupportedAndInconsistentAreErrors) {
  cv::Mat m(4, 4, CV_8UC1, cv::Scalar(1));
  ImageFrame f;
  expect_error([&] { decode_image(serialize_image(kHeader, m, "bayer_rggb8"), f); }, ErrorCode::kUnsupported,
               "encoding 'bayer_rggb8' is not supported");
  expect_error([&] { decode_image(serialize_image(kHeader, m, "bgr8"), f); }, ErrorCode::kBadData, "inconsistent");
}

TEST(DecodeCompressedImage, JpegPngAndDamage) {
  cv::Mat m(48, 64, CV_8UC1);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) m.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(4 * c);
  ImageFrame f;
  decode_compressed_image(serialize_compressed_image(kHeader, m, "png"), f);
  EXPECT_EQ(cv::norm(f.image, m, cv::NORM_INF), 0.0);
  decode_compressed_image(serialize_compressed_image(kHeader, m, "jpeg"), f);
  EXPECT_LE(cv::norm(f.image, m, cv::NORM_INF), 8.0);
  cv::Mat bgr(16, 16, CV_8UC3, cv::Scalar(10, 20, 30));
  decode_compressed_image(serialize_compressed_image(kHeader, bgr, "png"), f);
  EXPECT_EQ(f.image.type(), CV_8UC3);
  Bytes jpeg = serialize_compressed_image(kHeader, m, "jpeg");
  Bytes garbage = jpeg;
  // header (4 + 8 + 4 + 5), format (4 + 28), data length (4): the JPEG starts at byte 57.
  constexpr std::size_t kData = 57;
  ASSERT_EQ(jpeg[kData], 0xFF);
  for (std::size_t i = kData + 3; i < garbage.size(); ++i) garbage[i] = 0;  // keep the magic, wipe the rest
  expect_error([&] { decode_compressed_image(garbage, f); }, ErrorCode::kBadData, "cannot be decoded");
  Bytes not_image = jpeg;
  not_image[kData] = 'Q';
  expect_error([&] { decode_compressed_image(not_image, f); }, ErrorCode::kUnsupported, "neither JPEG nor PNG");
}

}  // namespace
}  // namespace hylivo::io
