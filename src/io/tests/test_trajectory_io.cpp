#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include <hylivo/common/error.hpp>
#include <hylivo/io/trajectory_io.hpp>

#include "test_util.hpp"

namespace hylivo::io {
namespace {

using test::expect_error;
using test::temp_dir;
using test::write_text;

TEST(TrajectoryIo, ReadsTumWithComments) {
  const auto p = temp_dir("traj") / "a.tum";
  write_text(p, "# t x y z qx qy qz qw\n\n1.5 1 2 3 0 0 0 1\n2.000000001 4 5 6 0 0 0.7071068 0.7071068 # c\n");
  const auto poses = read_trajectory(p, TrajectoryFormat::kTum);
  ASSERT_EQ(poses.size(), 2U);
  EXPECT_EQ(poses[0].stamp, 1'500'000'000);
  EXPECT_EQ(poses[1].stamp, 2'000'000'001);
  EXPECT_DOUBLE_EQ(poses[1].p_world_body.z(), 6.0);
  EXPECT_NEAR(poses[1].q_world_body.z(), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(poses[1].q_world_body.norm(), 1.0, 1e-12);
}

TEST(TrajectoryIo, ReadsNewerCollegeCsv) {
  const auto p = temp_dir("traj") / "gt.csv";
  write_text(p, "#sec,nsec,x,y,z,qx,qy,qz,qw\n1583836591,182590976,0.1,0.2,0.3,0,0,0,1\n"
                "1583836591,282590976,0.4,0.5,0.6,0,0,1,0\n");
  const auto poses = read_trajectory(p, TrajectoryFormat::kNewerCollege);
  ASSERT_EQ(poses.size(), 2U);
  EXPECT_EQ(poses[0].stamp, 1583836591LL * kNsPerSec + 182590976);
  EXPECT_DOUBLE_EQ(poses[1].p_world_body.x(), 0.4);
  EXPECT_DOUBLE_EQ(poses[1].q_world_body.z(), 1.0);
}

TEST(TrajectoryIo, ReadsSubtMrsCsvWithHeaderRow) {
  const auto p = temp_dir("traj") / "ground_truth_path.csv";
  write_text(p, "timestamp,x,y,z,qx,qy,qz,qw\n1650000000123456789,1,2,3,0,0,0,1\n1650000000223456789,1,2,4,0,0,0,1\n");
  const auto poses = read_trajectory(p, TrajectoryFormat::kSubtMrs);
  ASSERT_EQ(poses.size(), 2U);
  EXPECT_EQ(poses[0].stamp, 1650000000123456789LL);
  EXPECT_DOUBLE_EQ(poses[1].p_world_body.z(), 4.0);
}

TEST(TrajectoryIo, ErrorsNameTheProblem) {
  const auto dir = temp_dir("traj");
  expect_error([&] { read_trajectory(dir / "missing.tum", TrajectoryFormat::kTum); }, ErrorCode::kFileNotFound,
               "not found");
  write_text(dir / "short.tum", "1 2 3\n");
  expect_error([&] { read_trajectory(dir / "short.tum", TrajectoryFormat::kTum); }, ErrorCode::kBadData,
               "short.tum:1: expected 8 values");
  write_text(dir / "nan.tum", "1 0 0 0 0 0 0 1\n2 nan 0 0 0 0 0 1\n");
  expect_error([&] { read_trajectory(dir / "nan.tum", TrajectoryFormat::kTum); }, ErrorCode::kBadData,
               "nan.tum:2: non-finite");
  write_text(dir / "back.tum", "2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  expect_error([&] { read_trajectory(dir / "back.tum", TrajectoryFormat::kTum); }, ErrorCode::kBadData,
               "back.tum:2: time goes backwards");
  write_text(dir / "word.tum", "1 0 0 zero 0 0 0 1\n");
  expect_error([&] { read_trajectory(dir / "word.tum", TrajectoryFormat::kTum); }, ErrorCode::kBadData,
               "'zero' is not a number");
  write_text(dir / "empty.csv", "sec,nsec,x,y,z,qx,qy,qz,qw\n");
  expect_error([&] { read_trajectory(dir / "empty.csv", TrajectoryFormat::kNewerCollege); }, ErrorCode::kBadData,
               "holds no poses");
}

TEST(TrajectoryIo, TumWriterRoundTripsAndFlushesEachLine) {
  const auto p = temp_dir("traj") / "out.tum";
  StampedPose pose;
  pose.stamp = 1'700'000'000'123'456'789;
  pose.p_world_body = {1.25, -2.5, 3.125};
  pose.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  TumWriter writer(p);
  writer.write(pose);
  // Flushed: readable while the writer is still open.
  std::ifstream in(p);
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.substr(0, 21), "1700000000.123456789 ");
  const auto back = read_trajectory(p, TrajectoryFormat::kTum);
  ASSERT_EQ(back.size(), 1U);
  EXPECT_EQ(back[0].stamp, pose.stamp);
  EXPECT_TRUE(back[0].p_world_body.isApprox(pose.p_world_body, 1e-9));
  EXPECT_NEAR(back[0].q_world_body.angularDistance(pose.q_world_body), 0.0, 1e-7);
  EXPECT_EQ(writer.count(), 1U);
  EXPECT_EQ(format_tum_line(StampedPose{-500'000'000, {}, {}}).substr(0, 13), "-0.500000000 ");
}

TEST(TrajectoryIo, TumWriterUnwritablePathIsIoError) {
  expect_error([] { TumWriter w("/nonexistent-dir/x.tum"); }, ErrorCode::kIo, "cannot write");
}

TEST(Geodesy, EcefAndEnuMatchKnownValues) {
  // Equator / prime meridian at sea level: ECEF = (a, 0, 0).
  const Eigen::Vector3d e = geodetic_to_ecef(0, 0, 0);
  EXPECT_NEAR(e.x(), 6378137.0, 1e-6);
  EXPECT_NEAR(e.z(), 0.0, 1e-6);
  // 100 m up, and a small step north/east from a mid-latitude origin.
  const double lat = 22.5, lon = 113.9, alt = 50.0;
  const Eigen::Vector3d up = ecef_to_enu(geodetic_to_ecef(lat, lon, alt + 100), lat, lon, alt);
  EXPECT_NEAR(up.z(), 100.0, 1e-6);
  EXPECT_NEAR(up.head<2>().norm(), 0.0, 1e-6);
  const Eigen::Vector3d north = ecef_to_enu(geodetic_to_ecef(lat + 1e-4, lon, alt), lat, lon, alt);
  EXPECT_NEAR(north.y(), 11.0738, 1e-3);  // meridian radius 6344.76 km at 22.5 deg latitude
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  const Eigen::Vector3d east = ecef_to_enu(geodetic_to_ecef(lat, lon + 1e-4, alt), lat, lon, alt);
  EXPECT_GT(east.x(), 10.2);
  EXPECT_NEAR(east.y(), 0.0, 1e-3);
}

}  // namespace
}  // namespace hylivo::io
