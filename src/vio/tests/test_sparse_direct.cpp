// The whole sparse-direct update on rendered images of a textured room with
// known poses: it must recover a perturbed pose and follow an exposure change.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/lio/manifold.hpp>
#include <hylivo/vio/sparse_direct.hpp>

#include "synthetic_scene.hpp"

namespace hylivo::vio {
namespace {

struct Frame {
  ImageFrame image;
  std::vector<Eigen::Vector3d> points, normals;
  std::vector<unsigned char> on_plane;
  lio::LidarFrameContext context() const {
    lio::LidarFrameContext c;
    c.stamp = image.stamp;
    c.points_world = &points;
    c.normals_world = &normals;
    c.on_plane = &on_plane;
    return c;
  }
};

lio::State pose(double x, double y, double yaw) {
  lio::State s;
  s.p_world_imu = Eigen::Vector3d(x, y, 1.5);
  s.R_world_imu = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  s.P = lio::StateMatrix::Identity() * 1e-4;
  s.P.block<3, 3>(lio::kRot, lio::kRot) *= 10.0;   // ~1.8 deg
  s.P.block<3, 3>(lio::kPos, lio::kPos) *= 100.0;  // 10 cm
  s.P(lio::kExp, lio::kExp) = 0.1;
  return s;
}

class SparseDirectScene : public ::testing::Test {
 protected:
  SensorConfig sensors = testing::scene_sensors();
  Camera camera{sensors.camera};
  testing::Room room;

  Frame render(const lio::State& truth, TimeNs stamp, double gain) const {
    Frame f;
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    testing::camera_of(sensors, truth, R, p);
    f.image.stamp = stamp;
    f.image.image = room.render(camera, R, p, gain);
    room.scan(camera, R, p, 12, f.points, f.normals, f.on_plane);
    return f;
  }
};

double position_error(const lio::State& a, const lio::State& b) { return (a.p_world_imu - b.p_world_imu).norm(); }
double rotation_error(const lio::State& a, const lio::State& b) {
  return lio::log_so3(a.R_world_imu.transpose() * b.R_world_imu).norm();
}

TEST_F(SparseDirectScene, FirstFrameBuildsTheMapAndFillsStats) {
  SparseDirectUpdater sd(sensors, VioConfig{});
  lio::State x = pose(0.0, 0.0, 0.2);
  const lio::State before = x;
  const Frame f0 = render(x, 0, 1.0);
  FrameStats stats;
  sd.update(f0.image, f0.context(), x, stats);
  EXPECT_GT(sd.map().size(), 200);  // most of the 17x23 cells get a point
  EXPECT_EQ(stats.get(Column::kSparseMapSize), 0.0);
  EXPECT_EQ(stats.get(Column::kVisualMapPoints), sd.map().size());
  for (const Column c : {Column::kRetrieveMs, Column::kJacobianUpdateMs, Column::kGenerateMs,
                         Column::kUpdateMapPointsMs, Column::kUpdateRefPatchMs, Column::kVioTotalMs}) {
    EXPECT_TRUE(stats.has(c));
  }
  EXPECT_EQ(position_error(x, before), 0.0);  // nothing to update against yet
}

TEST_F(SparseDirectScene, RecoversAPerturbedPose) {
  SparseDirectUpdater sd(sensors, VioConfig{});
  lio::State x0 = pose(0.0, 0.0, 0.2);
  const Frame f0 = render(x0, 0, 1.0);
  FrameStats stats;
  sd.update(f0.image, f0.context(), x0, stats);

  const lio::State truth = pose(0.25, 0.1, 0.25);
  const Frame f1 = render(truth, 100'000'000, 1.0);
  lio::StateVector d = lio::StateVector::Zero();
  d.segment<3>(lio::kRot) = Eigen::Vector3d(0.004, -0.006, 0.008);
  d.segment<3>(lio::kPos) = Eigen::Vector3d(0.04, -0.03, 0.02);
  lio::State x = lio::boxplus(truth, d);
  const double p0 = position_error(x, truth), r0 = rotation_error(x, truth);
  sd.update(f1.image, f1.context(), x, stats);
  EXPECT_GT(stats.get(Column::kSparseMapSize), 100.0);
  EXPECT_GT(stats.get(Column::kVioPatchesUsed), 100.0);
  EXPECT_LT(position_error(x, truth), 0.15 * p0) << "from " << p0;
  EXPECT_LT(rotation_error(x, truth), 0.15 * r0) << "from " << r0;
  EXPECT_NEAR(x.inv_exposure, 1.0, 0.02);
  EXPECT_LT(x.P(lio::kPos, lio::kPos), 1e-2);  // the posterior is tighter than the prior
}

TEST_F(SparseDirectScene, InverseExposureFollowsAGainChange) {
  VioConfig raw;
  raw.illumination_window_px = 0;  // the normalisation divides a gain change out before τ sees it
  SparseDirectUpdater sd(sensors, raw);
  lio::State x = pose(0.0, 0.0, -0.1);
  const Frame f0 = render(x, 0, 1.0);
  FrameStats stats;
  sd.update(f0.image, f0.context(), x, stats);
  // The image gets darker by 0.8 (shorter exposure): τ must rise to 1/0.8.
  lio::State truth = pose(0.1, -0.05, -0.08);
  const Frame f1 = render(truth, 100'000'000, 0.8);
  lio::State x1 = truth;
  sd.update(f1.image, f1.context(), x1, stats);
  EXPECT_NEAR(x1.inv_exposure, 1.25, 0.03);
  EXPECT_EQ(stats.get(Column::kExposureInv), x1.inv_exposure);
  EXPECT_LT(position_error(x1, truth), 0.01);
}

TEST_F(SparseDirectScene, ExposureJumpIsResetBeforeTheGate) {
  // A light switch: the image gets 2.5x darker between two frames while the
  // filter's τ is tight (the random walk allows ~0.1 % per frame).
  const auto run = [&](double reset_sigma, double gain, FrameStats& stats, bool on_gate = false) {
    VioConfig c;
    c.illumination_window_px = 0;  // raw images: the jump reaches τ
    c.exposure_reset_sigma = reset_sigma;
    c.exposure_reset_on_gate = on_gate;
    SparseDirectUpdater sd(sensors, c);
    lio::State x = pose(0.0, 0.0, -0.1);
    const Frame f0 = render(x, 0, 1.0);
    sd.update(f0.image, f0.context(), x, stats);
    const lio::State truth = pose(0.1, -0.05, -0.08);
    const Frame f1 = render(truth, 100'000'000, gain);
    lio::State x1 = truth;
    x1.P(lio::kExp, lio::kExp) = 1e-6;
    sd.update(f1.image, f1.context(), x1, stats);
    return x1;
  };
  FrameStats off, on, steady_off, steady_on;
  const lio::State a = run(0.0, 0.4, off);
  const lio::State b = run(3.0, 0.4, on);
  // FAST-LIVO2: the gate at the predicted τ rejects nearly every patch.
  EXPECT_LT(off.get(Column::kVioPatchesUsed), 0.2 * on.get(Column::kVioPatchesUsed));
  EXPECT_LT(a.inv_exposure, 1.2);
  // Reset: τ at the brightness ratio, the patches pass the gate, the pose holds.
  EXPECT_NEAR(b.inv_exposure, 2.5, 0.1);
  EXPECT_GT(on.get(Column::kVioPatchesUsed), 100.0);
  EXPECT_LT(position_error(b, pose(0.1, -0.05, -0.08)), 0.01);
  // vio.exposure_reset_on_gate: the gate would reject most patches, the measured τ passes them.
  FrameStats gate, steady_gate;
  const lio::State g = run(0.0, 0.4, gate, true);
  EXPECT_NEAR(g.inv_exposure, 2.5, 0.1);
  EXPECT_GT(gate.get(Column::kVioPatchesUsed), 100.0);
  EXPECT_LT(position_error(g, pose(0.1, -0.05, -0.08)), 0.01);
  // No jump, no reset: the same estimate as without the check.
  const lio::State c = run(0.0, 1.0, steady_off);
  const lio::State d = run(3.0, 1.0, steady_on);
  const lio::State e = run(0.0, 1.0, steady_gate, true);
  EXPECT_EQ(c.inv_exposure, d.inv_exposure);
  EXPECT_EQ(c.p_world_imu, d.p_world_imu);
  EXPECT_EQ(c.inv_exposure, e.inv_exposure);
  EXPECT_EQ(c.p_world_imu, e.p_world_imu);
}

TEST_F(SparseDirectScene, TracksASequenceWithoutDrift) {
  SparseDirectUpdater sd(sensors, VioConfig{});
  lio::State x = pose(0.0, 0.0, 0.0);
  FrameStats stats;
  double worst = 0.0;
  for (int k = 0; k < 8; ++k) {
    const lio::State truth = pose(0.06 * k, 0.02 * k, 0.03 * k);
    // The prior: the truth offset by a constant 3 cm (a drifting LIO).
    lio::State prior = truth;
    prior.p_world_imu += Eigen::Vector3d(0.03, 0.0, 0.0);
    prior.P = x.P;
    prior.P.block<3, 3>(lio::kPos, lio::kPos) += Eigen::Matrix3d::Identity() * 1e-3;
    prior.inv_exposure = x.inv_exposure;
    x = k == 0 ? truth : prior;
    const Frame f = render(truth, k * 100'000'000LL, 1.0);
    sd.update(f.image, f.context(), x, stats);
    if (k > 0) worst = std::max(worst, position_error(x, truth));
  }
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(sd.map().size(), 200);
}

// The scan of a frame is placed in the world with the LiDAR posterior (here 5 cm off); the camera update
// corrects the pose. New map points must take the scan moved by that correction
// (vio.anchor_on_camera_pose), else they sit where the LiDAR posterior put them and the next frames pull
// the pose back there.
TEST_F(SparseDirectScene, NewMapPointsFollowTheCameraCorrection) {
  for (const bool anchor : {true, false}) {
    VioConfig config;
    config.anchor_on_camera_pose = anchor;
    SparseDirectUpdater sd(sensors, config);
    lio::State x0 = pose(0.0, 0.0, 0.2);
    const Frame f0 = render(x0, 0, 1.0);
    FrameStats stats;
    sd.update(f0.image, f0.context(), x0, stats);
    const int first_frame_points = sd.map().capacity_used();

    const lio::State truth = pose(0.3, 0.1, 0.25);
    Frame f1 = render(truth, 100'000'000, 1.0);
    const std::vector<Eigen::Vector3d> true_points = f1.points;
    const Eigen::Vector3d offset(0.0, 0.05, 0.0);  // the LiDAR posterior's error (sideways: new points land in view)
    for (Eigen::Vector3d& p : f1.points) p += offset;
    lio::State x = truth;
    x.p_world_imu += offset;
    sd.update(f1.image, f1.context(), x, stats);
    ASSERT_LT(position_error(x, truth), 0.2 * offset.norm());  // the camera corrected the pose
    double sum = 0.0;
    int n = 0;
    for (int i = first_frame_points; i < sd.map().capacity_used(); ++i) {
      const VisualPoint& p = sd.map().point(i);
      if (!p.alive || p.observations.front().stamp != f1.image.stamp) continue;
      double best = 1e9;
      for (const Eigen::Vector3d& q : true_points) best = std::min(best, (q - p.position).norm());
      sum += best;
      ++n;
    }
    ASSERT_GT(n, 10) << "anchor " << anchor;
    const double mean = sum / n;
    if (anchor) {
      EXPECT_LT(mean, 0.25 * offset.norm()) << n << " new points";
    } else {
      EXPECT_GT(mean, 0.6 * offset.norm()) << n << " new points";
    }
  }
}

// Vignetting (the simulator's 1 − 0.35 r²): a patch seen first near the centre and later near the
// corner looks 30 % darker, which the global τ absorbs unless the calibration divides it out.
TEST_F(SparseDirectScene, VignettingCalibrationKeepsTheInverseExposure) {
  const auto vignetted = [&](const Frame& f) {
    Frame out = f;
    const double norm = camera.cx() * camera.cx() + camera.cy() * camera.cy();
    for (int y = 0; y < out.image.image.rows; ++y) {
      auto* row = out.image.image.ptr<std::uint8_t>(y);
      for (int x = 0; x < out.image.image.cols; ++x) {
        const double r2 = ((x - camera.cx()) * (x - camera.cx()) + (y - camera.cy()) * (y - camera.cy())) / norm;
        row[x] = static_cast<std::uint8_t>(std::lround(row[x] * (1.0 - 0.35 * r2)));
      }
    }
    return out;
  };
  const auto run = [&](bool calibrated) {
    SensorConfig s = sensors;
    if (calibrated) s.camera.vignetting = {-0.35};
    VioConfig c;
    c.illumination_window_px = 0;  // the calibration alone (the normalisation also divides a fall-off out)
    SparseDirectUpdater sd(s, c);
    FrameStats stats;
    double worst = 0.0;
    lio::State x = pose(0.0, 0.0, 0.0);
    for (int k = 0; k < 8; ++k) {
      // Turning left: the points of the first frames drift to the image's right edge.
      const lio::State truth = pose(0.02 * k, 0.0, 0.05 * k);
      lio::State prior = truth;
      prior.P = x.P;
      prior.inv_exposure = x.inv_exposure;
      x = k == 0 ? truth : prior;
      const Frame f = vignetted(render(truth, k * 100'000'000LL, 1.0));
      sd.update(f.image, f.context(), x, stats);
      worst = std::max(worst, std::abs(std::log(x.inv_exposure)));
    }
    return worst;
  };
  const double plain = run(false), calibrated = run(true);
  EXPECT_LT(calibrated, 0.0015) << "uncalibrated " << plain;
  EXPECT_GT(plain, 3.0 * calibrated);  // measured: 0.0041 against 0.0004
}

// A lamp carried with the camera: its cone lights the image's centre and falls off towards the edges,
// fixed in the image while the scene moves through it (the simulator's headlamp, 0.6-1.0 of its cone
// angle). A patch that drifts outwards darkens across its width; on raw images the alignment follows the
// light, the illumination normalisation leaves the texture.
TEST_F(SparseDirectScene, LampCarriedWithTheCameraIsNormalisedOut) {
  const auto lamp_lit = [&](const Frame& f) {
    Frame out = f;
    const double r_inner = 0.35 * camera.cx(), r_outer = 0.9 * camera.cx();
    for (int y = 0; y < out.image.image.rows; ++y) {
      auto* row = out.image.image.ptr<std::uint8_t>(y);
      for (int x = 0; x < out.image.image.cols; ++x) {
        const double r = std::hypot(x - camera.cx(), y - camera.cy());
        const double u = std::clamp((r_outer - r) / (r_outer - r_inner), 0.0, 1.0);
        row[x] = static_cast<std::uint8_t>(std::lround(row[x] * (0.2 + 0.8 * u * u * (3.0 - 2.0 * u))));
      }
    }
    return out;
  };
  const auto run = [&](int window) {
    VioConfig c;
    c.illumination_window_px = window;
    SparseDirectUpdater sd(sensors, c);
    FrameStats stats;
    double worst = 0.0;
    lio::State x = pose(0.0, 0.0, 0.0);
    for (int k = 0; k < 8; ++k) {
      const lio::State truth = pose(0.02 * k, 0.0, 0.05 * k);  // turning: the points cross the cone's edge
      lio::State prior = truth;  // what the update adds to a perfect prior is its bias
      prior.P = x.P;
      prior.inv_exposure = x.inv_exposure;
      x = prior;
      const Frame f = lamp_lit(render(truth, k * 100'000'000LL, 1.0));
      sd.update(f.image, f.context(), x, stats);
      if (k > 0) worst = std::max(worst, position_error(x, truth));
    }
    return worst;
  };
  const double raw = run(0), normalised = run(VioConfig{}.illumination_window_px);
  std::printf("worst position error over the frames: raw %.4f m, normalised %.4f m\n", raw, normalised);
  EXPECT_LT(normalised, 0.5 * raw);
}

TEST(Vignetting, DividesTheFallOffOutAndRefusesBadCoefficients) {
  const int w = 64, h = 48;
  const double cx = 31.5, cy = 23.5;
  const Vignetting v({-0.35}, w, h, cx, cy);
  ASSERT_TRUE(v.enabled());
  cv::Mat img(h, w, CV_8UC1), bright(h, w, CV_8UC1), out;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double V = 1.0 - 0.35 * ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (cx * cx + cy * cy);
      img.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(120.0 * V));
      bright.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(250.0 * V));
    }
  }
  v.apply(img, out);
  double lo = 255.0, hi = 0.0;
  cv::minMaxLoc(out, &lo, &hi);
  EXPECT_GE(lo, 119.0);
  EXPECT_LE(hi, 121.0);
  bright.at<std::uint8_t>(0, 0) = 200;  // a surface brighter than 255 at the centre would read
  v.apply(bright, out);
  EXPECT_EQ(out.at<std::uint8_t>(0, 0), 255);  // 200 / 0.65 clips
  EXPECT_NEAR(out.at<std::uint8_t>(24, 32), 250, 1);
  EXPECT_NEAR(out.at<std::uint8_t>(47, 63), 250, 1);
  EXPECT_FALSE(Vignetting({}, w, h, cx, cy).enabled());
  EXPECT_THROW(Vignetting({-1.2}, w, h, cx, cy), Error);           // V < 0 in the corners
  EXPECT_THROW(Vignetting({-0.95}, w, h, cx, cy), Error);          // V = 0.05: a 20x gain
  EXPECT_THROW(Vignetting({0.1, 0.1, 0.1, 0.1}, w, h, cx, cy), Error);  // four coefficients
  EXPECT_THROW(v.apply(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0)), out), Error);
}

TEST_F(SparseDirectScene, WrongImageSizeIsADataError) {
  SparseDirectUpdater sd(sensors, VioConfig{});
  ImageFrame bad;
  bad.image = cv::Mat(100, 100, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(sd.begin_frame(bad), Error);
  VioConfig c;
  c.pyramid_levels = 7;
  EXPECT_THROW(SparseDirectUpdater(sensors, c), Error);
}

TEST(VisualMap, ObservationsAreCappedAndPointsEvicted) {
  VisualMap map(0.5, 3, 2);
  const Observation o;
  const int a = map.add({0, 0, 0}, {0, 0, 1}, o, 0);
  for (int i = 0; i < 5; ++i) map.add_observation(a, o);
  EXPECT_EQ(map.point(a).observations.size(), 3U);
  map.add({10, 0, 0}, {0, 0, 1}, o, 1);
  map.add({0.1, 0, 0}, {0, 0, 1}, o, 2);
  EXPECT_EQ(map.size(), 3);
  ASSERT_NE(map.voxel(map.key_of({0.2, 0.2, 0.2})), nullptr);
  EXPECT_EQ(map.voxel(map.key_of({0.2, 0.2, 0.2}))->size(), 2U);
  map.evict({0, 0, 0}, 5.0, 3, 100);  // drops the far point
  EXPECT_EQ(map.size(), 2);
  map.evict({0, 0, 0}, 5.0, 200, 199);  // drops the point unseen since frame 0
  EXPECT_EQ(map.size(), 1);
  EXPECT_EQ(map.voxel(map.key_of({0.2, 0.2, 0.2}))->size(), 1U);
}

}  // namespace
}  // namespace hylivo::vio
