// The estimator pipeline end to end on the synthetic box room (LIO only):
// accuracy against ground truth, determinism, frame statistics, bad input.
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/lio/testing/alignment.hpp>
#include <hylivo/lio/testing/synthetic_world.hpp>
#include <hylivo/pipeline/odometry.hpp>

namespace hylivo::pipeline {
namespace {

struct Collect : OutputSink {
  std::vector<StampedPose> poses;
  std::vector<FrameStats> frames;
  void on_pose(const StampedPose& p) override { poses.push_back(p); }
  void on_frame(const FrameStats& f) override { frames.push_back(f); }
};

struct Feed : lio::testing::SequenceSink {
  Odometry& odom;
  explicit Feed(Odometry& o) : odom(o) {}
  void imu(const ImuSample& s) override { odom.push(s); }
  void scan(const LidarScan& s) override { odom.push(s); }
};

Config lio_config(const lio::testing::WorldOptions& wo) {
  Config c;
  c.frontend = Frontend::kLio;
  c.sensors.topics.camera = "";
  c.sensors.lidar.T_imu_lidar.setIdentity();
  c.sensors.lidar.T_imu_lidar.topLeftCorner<3, 3>() = wo.T_imu_lidar.R;
  c.sensors.lidar.T_imu_lidar.topRightCorner<3, 1>() = wo.T_imu_lidar.t;
  c.sensors.imu.gyro_noise = std::max(wo.gyro_noise, 1e-3);
  c.sensors.imu.accel_noise = std::max(wo.accel_noise, 1e-2);
  c.run.threads = 2;
  return c;
}

struct RunResult {
  Collect out;
  double rmse = 0.0;
  double max_err = 0.0;
};

void run_sequence(const lio::testing::WorldOptions& wo, double duration, RunResult& r) {
  lio::testing::SyntheticWorld world(wo);
  Odometry odom(lio_config(wo), r.out);
  Feed feed(odom);
  lio::testing::play(world, duration, feed);
  odom.finish();
  std::vector<Eigen::Vector3d> est;
  std::vector<Eigen::Vector3d> gt;
  for (const StampedPose& p : r.out.poses) {
    est.push_back(p.p_world_body);
    gt.push_back(world.pose(to_seconds(p.stamp)).t);
  }
  // APE after SE(3) alignment, as `hylivo eval` computes it.
  const lio::Se3 A = lio::testing::align_se3(est, gt);
  for (std::size_t i = 0; i < est.size(); ++i) r.max_err = std::max(r.max_err, (A * est[i] - gt[i]).norm());
  r.rmse = lio::testing::aligned_rmse(est, gt);
}

lio::testing::WorldOptions noisy_world() {
  lio::testing::WorldOptions wo;
  wo.range_noise_m = 0.01;
  wo.gyro_noise = 2e-3;
  wo.accel_noise = 2e-2;
  return wo;
}

TEST(Odometry, LioTracksSyntheticRoomWithinThreeCentimetres) {
  RunResult r;
  run_sequence(noisy_world(), 8.0, r);
  ASSERT_GE(r.out.poses.size(), 60U);  // ~ one step per scan after the 1 s at rest
  std::printf("LIO on the synthetic room: APE RMSE %.4f m, max %.4f m over %zu poses\n", r.rmse, r.max_err,
              r.out.poses.size());
  // Current figure ≈ 1.6 cm; issue 7's target on the simulator's `steady` is 1 cm.
  EXPECT_LT(r.rmse, 0.03) << "max " << r.max_err;
  const FrameStats& f = r.out.frames.back();
  EXPECT_GT(f.get(Column::kLioPointsEffective), 100.0);
  EXPECT_GE(f.get(Column::kLioIterations), 1.0);
  EXPECT_GT(f.get(Column::kLioEigPosMin), 0.0);
  EXPECT_TRUE(f.has(Column::kLioUpdateMs) && f.has(Column::kLioMapUpdateMs) && f.has(Column::kLioDownsampleMs));
  EXPECT_EQ(f.kind, StepKind::kLidar);
}

TEST(Odometry, SameInputGivesTheSameTrajectory) {
  RunResult a;
  RunResult b;
  run_sequence(noisy_world(), 3.0, a);
  run_sequence(noisy_world(), 3.0, b);
  ASSERT_EQ(a.out.poses.size(), b.out.poses.size());
  for (std::size_t i = 0; i < a.out.poses.size(); ++i) {
    EXPECT_EQ(a.out.poses[i].stamp, b.out.poses[i].stamp);
    EXPECT_EQ(a.out.poses[i].p_world_body, b.out.poses[i].p_world_body);
    EXPECT_EQ(a.out.poses[i].q_world_body.coeffs(), b.out.poses[i].q_world_body.coeffs());
  }
}

TEST(Odometry, RejectsImuTimeGoingBackwards) {
  Collect out;
  Odometry odom(lio_config({}), out);
  odom.push(ImuSample{1'000'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)});
  odom.push(ImuSample{1'000'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)});  // duplicate: dropped
  try {
    odom.push(ImuSample{900'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)});
    FAIL() << "expected kBadData";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kBadData);
    EXPECT_NE(std::string(e.what()).find("backwards"), std::string::npos);
  }
}

TEST(Odometry, EmptyScansAndImuGapsKeepPredicting) {
  Collect out;
  Odometry odom(lio_config({}), out);
  TimeNs t = 0;
  for (int i = 0; i < 40; ++i, t += 5'000'000) {
    odom.push(ImuSample{t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)});
  }
  LidarScan empty;
  empty.stamp = t;
  odom.push(empty);
  t += 300'000'000;  // a 0.3 s IMU gap
  odom.push(ImuSample{t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)});
  LidarScan one;
  one.stamp = t - 100'000'000;
  one.points.push_back({3.F, 0.F, 0.F, 1.F, 50'000'000, 0});
  odom.push(one);
  odom.finish();
  ASSERT_EQ(out.poses.size(), 2U);
  EXPECT_LT(out.poses.back().p_world_body.norm(), 1e-6);  // at rest: stays put
  EXPECT_EQ(out.frames.front().get(Column::kLioPointsEffective), 0.0);
}

// A sink that also publishes a gray image at a fixed rate, after each IMU sample past its time.
struct FeedWithImages : Feed {
  double rate_hz;
  TimeNs next = 0;
  TimeNs gap_from = 0;  ///< no images in [gap_from, gap_to)
  TimeNs gap_to = 0;
  cv::Mat gray = cv::Mat(480, 640, CV_8UC1, cv::Scalar(128));
  FeedWithImages(Odometry& o, double rate) : Feed(o), rate_hz(rate) {}
  void imu(const ImuSample& s) override {
    Feed::imu(s);
    while (next <= s.stamp) {
      if (next > 0 && !(next >= gap_from && next < gap_to)) odom.push(ImageFrame{next, gray});
      next += static_cast<TimeNs>(1e9 / rate_hz);
    }
  }
};

TEST(Odometry, MaxCameraRateThinsTheImages) {
  for (const double max_rate : {0.0, 10.0}) {
    lio::testing::WorldOptions wo = noisy_world();
    lio::testing::SyntheticWorld world(wo);
    Config c = lio_config(wo);
    c.frontend = Frontend::kSd;
    c.sensors.topics.camera = "/camera";
    c.run.max_camera_rate_hz = max_rate;
    Collect out;
    Odometry odom(c, out);
    FeedWithImages feed(odom, 20.0);
    lio::testing::play(world, 3.0, feed);
    odom.finish();
    int camera_steps = 0;
    for (const FrameStats& f : out.frames) camera_steps += f.kind == StepKind::kCamera ? 1 : 0;
    // About 3 s of images after the static initialisation, at 20 or 10 Hz.
    if (max_rate == 0.0) {
      EXPECT_GT(camera_steps, 40) << "every image is a step";
    } else {
      EXPECT_GT(camera_steps, 20);
      EXPECT_LE(camera_steps, 31) << "at most 10 images per second";
    }
  }
}

// With extraction ahead (run.overlap_extraction) an image's step waits for the
// next image; the steps, their kinds and the poses stay those of the plain
// schedule, through a 1 s camera gap (LiDAR-only steps) and at the end.
TEST(Odometry, ExtractionAheadKeepsTheStepsThroughACameraGap) {
  std::vector<Collect> outs(2);
  for (int ahead = 0; ahead < 2; ++ahead) {
    lio::testing::WorldOptions wo = noisy_world();
    lio::testing::SyntheticWorld world(wo);
    Config c = lio_config(wo);
    c.frontend = Frontend::kOrbHd;
    c.sensors.topics.camera = "/camera";
    c.run.overlap_extraction = ahead == 1;
    Odometry odom(c, outs[static_cast<std::size_t>(ahead)]);
    FeedWithImages feed(odom, 20.0);
    cv::RNG rng(5);
    rng.fill(feed.gray, cv::RNG::UNIFORM, 0, 255);  // texture: ORB finds keypoints
    feed.gap_from = 1'500'000'000;
    feed.gap_to = 2'500'000'000;
    lio::testing::play(world, 3.0, feed);
    odom.finish();
  }
  const Collect& plain = outs[0];
  const Collect& ahead = outs[1];
  ASSERT_EQ(plain.frames.size(), ahead.frames.size());
  int camera = 0;
  int lidar_in_gap = 0;
  for (std::size_t k = 0; k < plain.frames.size(); ++k) {
    ASSERT_EQ(plain.frames[k].stamp, ahead.frames[k].stamp) << "step " << k;
    ASSERT_EQ(plain.frames[k].kind, ahead.frames[k].kind) << "step " << k;
    ASSERT_EQ(plain.poses[k].p_world_body, ahead.poses[k].p_world_body) << "step " << k;
    camera += plain.frames[k].kind == StepKind::kCamera ? 1 : 0;
    const bool in_gap = plain.frames[k].stamp > 1'600'000'000 && plain.frames[k].stamp < 2'400'000'000;
    lidar_in_gap += in_gap && plain.frames[k].kind == StepKind::kLidar ? 1 : 0;
  }
  EXPECT_GT(camera, 20);
  EXPECT_GE(lidar_in_gap, 3) << "the LiDAR keeps stepping while no image comes";
  EXPECT_EQ(plain.frames.back().stamp, ahead.frames.back().stamp);
}

TEST(Odometry, UnbuiltFrontendIsAClearConfigError) {
  Collect out;
  Config c;
  c.frontend = Frontend::kXfeatLg;
  c.sensors.topics.camera = "/camera";
  try {
    Odometry odom(c, out);
    // A later build may provide the front-end; then constructing it is fine.
  } catch (const Error& e) {
    EXPECT_TRUE(e.code() == ErrorCode::kConfig || e.code() == ErrorCode::kModelMissing) << e.what();
  }
}

}  // namespace
}  // namespace hylivo::pipeline
