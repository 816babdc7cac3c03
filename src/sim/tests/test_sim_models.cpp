// Unit tests of the simulator's models: trajectory derivatives, IMU, camera
// projection, LiDAR geometry and the degeneracy of the cave's smooth stretches.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/common/so3.hpp>
#include <hylivo/sim/camera_model.hpp>
#include <hylivo/sim/camera_sim.hpp>
#include <hylivo/sim/degeneracy.hpp>
#include <hylivo/sim/imu_sim.hpp>
#include <hylivo/sim/simulator.hpp>
#include <hylivo/sim/world.hpp>

namespace hylivo::sim {
namespace {

SimConfig lidar_only(const std::string& scenario, double duration) {
  ScenarioOptions o;
  o.scenario = scenario;
  o.duration_s = duration;
  o.overrides = {"camera.enabled=false"};
  return resolve_config(o);
}

TEST(Trajectory, DerivativesMatchNumericalDifferentiation) {
  for (const std::string& name : scenario_names()) {
    const World world(lidar_only(name, 60.0));
    const Trajectory& tr = world.trajectory();
    for (double t : {0.5, 2.7, 3.9, 9.4, 13.9, 31.2}) {
      const double h = 1e-4;
      const BodyState s = tr.state(t), sp = tr.state(t + h), sm = tr.state(t - h);
      EXPECT_LT(((sp.p_world - sm.p_world) / (2 * h) - s.v_world).norm(), 1e-5) << name << " t=" << t;
      EXPECT_LT(((sp.v_world - sm.v_world) / (2 * h) - s.a_world).norm(), 1e-4) << name << " t=" << t;
      const Eigen::Vector3d w = so3::log(sm.R_world_body.transpose() * sp.R_world_body) / (2 * h);
      EXPECT_LT((w - s.omega_body).norm(), 1e-5) << name << " t=" << t;
    }
    // At rest for the first 2 s: no motion at all.
    const BodyState r = tr.state(1.0);
    EXPECT_LT(r.v_world.norm() + r.a_world.norm() + r.omega_body.norm(), 1e-9) << name;
    EXPECT_LT((world.T_world_imu(0.0).matrix() - Eigen::Matrix4d::Identity()).norm(), 1e-9) << name;
  }
}

TEST(Lidar, BlockedRearSectorHasNoReturnsAndEndsTheSweepEarly) {
  const World world(lidar_only("hall", 3.0));  // lidar.blocked_deg = 50
  ASSERT_DOUBLE_EQ(world.config().lidar.blocked_deg, 50.0);
  const Trajectory& tr = world.trajectory();
  const SimulatedScan s = world.lidar().scan(0, 0.0, 0, [&](double t) { return tr.pose(t); });
  ASSERT_GT(s.scan.points.size(), 10000U);
  double max_az = 0.0;
  std::int32_t last = 0;
  for (const LidarPoint& p : s.scan.points) {
    max_az = std::max(max_az, std::abs(std::atan2(static_cast<double>(p.y), static_cast<double>(p.x))));
    last = std::max(last, p.offset_ns);
  }
  const double edge = M_PI - 25.0 * M_PI / 180.0;  // 25 deg either side of the rear (-x)
  EXPECT_LT(max_az, edge + 1e-3);
  EXPECT_GT(max_az, edge - 0.02);  // the sector is blocked, nothing more
  // The truth's last-return row follows the last unblocked column.
  EXPECT_NEAR(last_firing_offset_s(world.config().lidar), last * 1e-9, 1e-4);
  EXPECT_LT(last_firing_offset_s(world.config().lidar), 0.1 * (1.0 - 25.0 / 360.0) + 1e-4);
}

TEST(Imu, IntegratingOneSecondFromTruthMatchesTruth) {
  const World world(lidar_only("quad", 20.0));
  const Trajectory& tr = world.trajectory();
  ImuSimulator imu(world.config().imu, 7);
  const double rate = world.config().imu.rate_hz, dt = 1.0 / rate;
  const double t0 = 8.0;
  std::vector<ImuSample> samples;
  for (int k = 0; k <= static_cast<int>(rate); ++k) samples.push_back(imu.sample(tr.state(t0 + k * dt), 0));
  BodyState s = tr.state(t0);
  Eigen::Matrix3d R = s.R_world_body;
  Eigen::Vector3d p = s.p_world, v = s.v_world;
  const Eigen::Vector3d g(0, 0, -kGravity);
  for (std::size_t k = 0; k + 1 < samples.size(); ++k) {  // midpoint integration
    const Eigen::Vector3d w = 0.5 * (samples[k].gyro + samples[k + 1].gyro);
    const Eigen::Matrix3d R1 = R * so3::exp(w * dt);
    const Eigen::Vector3d a = 0.5 * (R * samples[k].accel + R1 * samples[k + 1].accel) + g;
    p += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
    R = R1;
  }
  const BodyState e = tr.state(t0 + 1.0);
  EXPECT_LT((p - e.p_world).norm(), 0.05);
  EXPECT_LT(so3::log(R.transpose() * e.R_world_body).norm(), 0.01);
}

TEST(CameraProjection, UnprojectInvertsProject) {
  for (const auto model : {hylivo::CameraModel::kPinholeRadtan, hylivo::CameraModel::kEquidistant}) {
    CameraSimConfig c;
    c.model = model;
    if (model == hylivo::CameraModel::kEquidistant) c.distortion = {0.02, -0.01, 0.003, -0.001};
    c.width = 64, c.height = 48, c.cx = 31.5, c.cy = 23.5, c.fx = c.fy = 40;
    const CameraProjection cam(c);
    for (const Eigen::Vector2d& px : {Eigen::Vector2d(3.2, 5.1), Eigen::Vector2d(31.5, 23.5), Eigen::Vector2d(60.7, 44.9)}) {
      const auto back = cam.project(cam.unproject(px) * 3.0);
      ASSERT_TRUE(back.has_value());
      EXPECT_LT((*back - px).norm(), 1e-6);
    }
  }
  CameraSimConfig bad;
  bad.distortion = {0.1};
  EXPECT_THROW(CameraProjection{bad}, Error);
}

/// One spinning scan from a fixed pose at scene position (x, 0, 0.1).
LidarInformation info_at(const World& world, double x, double z = 0.1) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, 0.0, z);
  const SimulatedScan s = world.lidar().scan(0, 0.0, to_stamp(0.0), [&](double) { return T; });
  return lidar_information(s.truth, T.linear(), world.config().lidar.range_noise_m);
}

TEST(Degeneracy, CaveSmoothStretchIsDegenerateAlongTheAxis) {
  const World world(lidar_only("cave", 60.0));
  const LidarInformation mid = info_at(world, 43.0);  // middle of the first 70 m smooth stretch
  std::printf("cave position eigenvalue ratio: smooth stretch %.2e (%d points), chamber %.2e\n",
              mid.position_ratio(), mid.points, info_at(world, 0.0).position_ratio());
  EXPECT_GT(mid.points, 10000);
  EXPECT_LT(mid.position_ratio(), 1e-3);
  EXPECT_GT(std::abs(mid.weakest_direction.x()), 0.99);  // the tunnel axis
  const LidarInformation chamber = info_at(world, 0.0);   // the irregular start chamber
  EXPECT_GT(chamber.position_ratio(), 1e-2);
}

TEST(Degeneracy, CorridorHasNoInformationAlongItsAxis) {
  const World world(lidar_only("corridor", 40.0));
  for (const double x : {0.0, 24.0, 48.0}) {  // start, middle, end of the 40 s walk
    const LidarInformation info = info_at(world, x);
    std::printf("corridor x=%.0f: position eigenvalue ratio %.2e (%d points)\n", x, info.position_ratio(), info.points);
    EXPECT_GT(info.points, 10000);
    EXPECT_LT(info.position_ratio(), 1e-6) << "x=" << x;  // six exact planes, end walls out of reach
    EXPECT_GT(std::abs(info.weakest_direction.x()), 0.999);
  }
}

TEST(Illumination, CorridorLampsSwitchWithinTheirRamp) {
  const World world(lidar_only("corridor", 40.0));
  const SimConfig& c = world.config();
  ASSERT_FALSE(c.illumination.lights.empty());
  const Illumination& light = world.illumination();
  const Eigen::Isometry3d T = world.T_world_imu(0.0);
  const auto lamp_sum = [&](double t) {
    double sum = 0.0;
    for (const auto& l : light.at(t, T).lights) sum += l.w();
    return sum;
  };
  const double on = lamp_sum(7.9);
  EXPECT_GT(on, 0.0);
  EXPECT_NEAR(lamp_sum(8.02) / on, 0.5, 1e-6);  // halfway through the 40 ms switch at 8 s
  EXPECT_EQ(lamp_sum(8.05), 0.0);
  EXPECT_NEAR(lamp_sum(10.6) / on, 1.0, 1e-9);  // back on after 2.5 s
  EXPECT_EQ(lamp_sum(20.0), 0.0);               // low light: lamps off
  EXPECT_EQ(c.camera.gain_steps.size(), 4U);    // gain 16 during the low light
}

// motion.aggressive: the bursts reach the configured angular rate, and only in bursts.
TEST(Trajectory, AggressiveBurstsPeakAtTheConfiguredRate) {
  const World shaken(lidar_only("corridor_shake", 40.0));
  ASSERT_EQ(shaken.config().motion.aggressive, 1.0);
  ScenarioOptions calm_options;
  calm_options.scenario = "corridor_shake";
  calm_options.duration_s = 40.0;
  calm_options.overrides = {"camera.enabled=false", "motion.aggressive=0"};
  const World calm(resolve_config(calm_options));
  const auto rates = [](const World& w) {
    double peak = 0.0;
    int fast = 0, n = 0;
    for (double t = 4.0; t < 40.0; t += 0.001, ++n) {
      const double r = w.trajectory().state(t).omega_body.norm();
      peak = std::max(peak, r);
      fast += r > 1.0 ? 1 : 0;
    }
    return std::pair{peak, static_cast<double>(fast) / n};
  };
  const auto [peak, fast] = rates(shaken);
  const auto [calm_peak, calm_fast] = rates(calm);
  std::printf("corridor_shake: peak %.2f rad/s, %.0f %% of the time over 1 rad/s; without bursts %.2f rad/s\n", peak,
              100.0 * fast, calm_peak);
  EXPECT_GT(peak, 2.7);
  EXPECT_LT(peak, 3.6);  // 3 rad/s from the bursts, plus the walk's own turning
  EXPECT_GT(fast, 0.1);
  EXPECT_LT(fast, 0.5);  // bursts, not a constant shake
  EXPECT_LT(calm_peak, 1.0);
  EXPECT_EQ(calm_fast, 0.0);
}

// Motion blur is rendered over the exposure along the trajectory: at a burst's peak the image is the
// average of sharp images along the exposure, not the sharp image of its mid-time.
TEST(CameraSim, MotionBlurIsIntegratedAlongTheTrajectory) {
  ScenarioOptions o;
  o.scenario = "corridor_shake";
  o.duration_s = 40.0;
  World blurred(resolve_config(o));
  o.overrides = {"camera.max_subexposures=1"};
  World sharp(resolve_config(o));
  double t_peak = 0.0, peak = 0.0;
  for (double t = 4.0; t < 40.0; t += 0.001) {
    const double r = blurred.trajectory().state(t).omega_body.norm();
    if (r > peak) peak = r, t_peak = t;
  }
  const double e = blurred.config().camera.exposure_s;
  const RenderedImage b = blurred.camera().render(0, t_peak, {e, 1.0}, blurred.trajectory());
  // Sharp images (one sub-exposure, same frame: same pixel noise) at five instants of the exposure.
  cv::Mat mean = cv::Mat::zeros(b.image.size(), CV_32F), mid;
  for (int k = 0; k < 5; ++k) {
    const double t = t_peak + ((k + 0.5) / 5.0 - 0.5) * e;
    const RenderedImage s = sharp.camera().render(0, t, {e, 1.0}, sharp.trajectory());
    ASSERT_EQ(s.subexposures, 1);
    cv::Mat f;
    s.image.convertTo(f, CV_32F);
    mean += f / 5.0;
    if (k == 2) mid = f;
  }
  cv::Mat blurred_f;
  b.image.convertTo(blurred_f, CV_32F);
  const double to_mean = cv::mean(cv::abs(blurred_f - mean))[0];
  const double to_mid = cv::mean(cv::abs(blurred_f - mid))[0];
  const RenderedImage still = blurred.camera().render(1, 1.0, {e, 1.0}, blurred.trajectory());  // at rest
  std::printf("blur at %.2f s (%.2f rad/s): %d sub-exposures, streak %.1f px; |blurred - mean of 5 sharp| %.2f DN, "
              "|blurred - sharp mid-exposure| %.2f DN\n",
              t_peak, peak, b.subexposures, b.blur_px, to_mean, to_mid);
  EXPECT_GT(b.subexposures, 8);
  EXPECT_GT(b.blur_px, 9.0);
  EXPECT_LT(to_mean, 0.6 * to_mid);
  EXPECT_LT(still.blur_px, 0.1);
  EXPECT_EQ(still.subexposures, 1);
}

TEST(Degeneracy, SteadyHallIsWellConstrained) {
  const World world(lidar_only("steady", 10.0));
  EXPECT_GT(info_at(world, 0.0).position_ratio(), 0.05);
  EXPECT_GT(info_at(World(lidar_only("hall", 10.0)), 0.0, 1.4).position_ratio(), 0.05);
}

TEST(Degeneracy, TunnelIsWeakAlongTheAxis) {
  const World world(lidar_only("tunnel", 40.0));
  const LidarInformation mid = info_at(world, 8.0, 1.3);  // between two cabinets (scene x = -2 and 18, +-2 m)
  std::printf("tunnel position eigenvalue ratio between cabinets: %.2e (%d points)\n", mid.position_ratio(), mid.points);
  EXPECT_LT(mid.position_ratio(), 2e-2);
  EXPECT_GT(std::abs(mid.weakest_direction.x()), 0.95);  // the tunnel axis
}

TEST(Config, UnknownOverrideKeyIsAConfigError) {
  ScenarioOptions o;
  o.overrides = {"camera.exposure=0.01"};
  try {
    (void)resolve_config(o);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
  }
  o.overrides.clear();
  o.scenario = "forest";
  EXPECT_THROW((void)resolve_config(o), Error);
  // Bursts of shaking with impossible settings: one clear config error, no trajectory.
  o.scenario = "corridor_shake";
  for (const char* bad : {"motion.aggressive=-1", "motion.burst_s=0.1", "motion.peak_rate_rad_s=0"}) {
    o.overrides = {bad};
    try {
      (void)build_scenario(resolve_config(o));
      ADD_FAILURE() << "expected an error for " << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kConfig) << bad;
      EXPECT_NE(std::string(e.what()).find("motion."), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace hylivo::sim
