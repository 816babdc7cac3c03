#pragma once
// LIO-only vs LIO + sparse-direct on one synthetic sequence of the LIO test
// world, with camera images rendered at the ground-truth pose (box_scene.hpp).
// Each step: predict → LiDAR update → (optionally) the camera update at the
// same stamp with the LiDAR posterior as prior, exactly as the pipeline does.
#include <cmath>
#include <functional>
#include <vector>

#include <hylivo/common/timer.hpp>
#include <hylivo/lio/estimator.hpp>
#include <hylivo/lio/testing/synthetic_world.hpp>
#include <hylivo/vio/sparse_direct.hpp>

#include "box_scene.hpp"

namespace hylivo::vio::testing {

struct RunOptions {
  lio::testing::WorldOptions world;
  lio::LioConfig lio;
  VioConfig vio;
  bool with_sd = true;
  double duration_s = 20.0;
  int width = 640, height = 480;
  std::function<double(double)> gain = [](double) { return 1.0; };  ///< image gain over time
  std::function<double(double, int)> face_light;  ///< local light per (time, face); empty: uniform
};

struct RunResult {
  double rmse_m = 0.0, max_m = 0.0;
  Eigen::Vector3d rmse_axis = Eigen::Vector3d::Zero();  ///< per-axis RMSE (m)
  double estimator_s = 0.0;   ///< LIO + VIO wall time (rendering excluded)
  double realtime_factor = 0.0;
  double exposure_correlation = 0.0;  ///< Pearson r of τ against gain(t0)/gain(t)
  double exposure_max_rel_error = 0.0;
  double median_vio_ms = 0.0;
  double mean_patches = 0.0;
  double mean_rejected = 0.0;  ///< patches rejected by the error gate per frame
  int steps = 0;
};

inline SensorConfig run_sensors(const RunOptions& o) {
  SensorConfig s;
  s.lidar.T_imu_lidar.setIdentity();
  s.lidar.T_imu_lidar.topLeftCorner<3, 3>() = o.world.T_imu_lidar.R;
  s.lidar.T_imu_lidar.topRightCorner<3, 1>() = o.world.T_imu_lidar.t;
  s.imu.gyro_noise = std::max(o.world.gyro_noise, 1e-3);
  s.imu.accel_noise = std::max(o.world.accel_noise, 1e-2);
  s.camera.width = o.width;
  s.camera.height = o.height;
  s.camera.fx = s.camera.fy = 0.625 * o.width;
  s.camera.cx = 0.5 * o.width - 0.5;
  s.camera.cy = 0.5 * o.height - 0.5;
  Eigen::Matrix4d T_cam_imu = Eigen::Matrix4d::Identity();
  T_cam_imu.topLeftCorner<3, 3>() = R_cam_imu();
  T_cam_imu.topRightCorner<3, 1>() = Eigen::Vector3d(0.02, -0.05, 0.03);
  s.camera.T_cam_lidar = T_cam_imu * s.lidar.T_imu_lidar;
  return s;
}

inline double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const auto n = static_cast<double>(a.size());
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= n;
  mb /= n;
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += (a[i] - ma) * (b[i] - mb);
    aa += (a[i] - ma) * (a[i] - ma);
    bb += (b[i] - mb) * (b[i] - mb);
  }
  return aa > 0 && bb > 0 ? ab / std::sqrt(aa * bb) : 0.0;
}

class LioSdRun : public lio::testing::SequenceSink {
 public:
  explicit LioSdRun(const RunOptions& o)
      : o_(o), sensors_(run_sensors(o)), world_(o.world), scene_(o.world), camera_(sensors_.camera),
        lio_(o.lio, sensors_) {
    if (o.with_sd) sd_ = std::make_unique<SparseDirectUpdater>(sensors_, o.vio);
  }

  RunResult run() {
    lio::testing::play(world_, o_.duration_s, *this);
    RunResult r = result_;
    const auto n = static_cast<double>(std::max(1, r.steps));
    r.rmse_m = std::sqrt(sum_sq_ / n);
    r.rmse_axis = (sum_axis_ / n).cwiseSqrt();
    r.realtime_factor = o_.duration_s / std::max(1e-9, r.estimator_s);
    if (!tau_.empty()) {
      r.exposure_correlation = pearson(tau_, tau_true_);
      std::vector<double> v = vio_ms_;
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
      r.median_vio_ms = v[v.size() / 2];
      r.mean_patches = patches_ / static_cast<double>(tau_.size());
      r.mean_rejected = rejected_ / static_cast<double>(tau_.size());
    }
    return r;
  }

  void imu(const ImuSample& s) override {
    lio_.add_imu(s);
    while (!waiting_.empty() && lio_.initialized()) {
      const LidarScan& scan = waiting_.front();
      const TimeNs end = scan.points.empty() ? scan.stamp : scan.stamp + scan.points.back().offset_ns;
      if (end > lio_.imu_time()) break;
      step(scan, end);
      waiting_.erase(waiting_.begin());
    }
  }
  void scan(const LidarScan& s) override {
    if (lio_.initialized()) waiting_.push_back(s);
  }

 private:
  void step(const LidarScan& scan, TimeNs end) {
    points_.clear();
    for (const LidarPoint& p : scan.points) points_.push_back({{p.x, p.y, p.z}, scan.stamp + p.offset_ns});
    const double t = to_seconds(end);
    const lio::Se3 truth = world_.pose(t);
    ImageFrame image;
    if (sd_) {  // rendering is the "sensor", not timed
      const Eigen::Matrix3d R_world_cam = truth.R * R_cam_imu().transpose();
      const Eigen::Vector3d p_world_cam = truth.t - R_world_cam * Eigen::Vector3d(0.02, -0.05, 0.03);
      image.stamp = end;
      std::function<double(int)> light;
      if (o_.face_light) light = [this, t](int face) { return o_.face_light(t, face); };
      image.image = scene_.render(camera_, R_world_cam, p_world_cam, o_.gain(t), light);
    }
    FrameStats stats;
    Stopwatch sw;
    lio_.predict(end);
    lio_.update(points_, stats);
    if (sd_) {
      sd_->update(image, lio_.context(), lio_.state(), stats);
      if (tau_.empty()) gain0_ = o_.gain(t);
      tau_.push_back(lio_.state().inv_exposure);
      tau_true_.push_back(gain0_ / o_.gain(t));
      result_.exposure_max_rel_error =
          std::max(result_.exposure_max_rel_error, std::abs(tau_.back() / tau_true_.back() - 1.0));
      vio_ms_.push_back(stats.get(Column::kVioTotalMs));
      patches_ += stats.get(Column::kVioPatchesUsed);
      rejected_ += stats.get(Column::kVioPatchesRejected);
    }
    result_.estimator_s += 1e-3 * sw.elapsed_ms();
    const Eigen::Vector3d e = lio_.state().p_world_imu - truth.t;
    sum_sq_ += e.squaredNorm();
    sum_axis_ += e.cwiseAbs2();
    result_.max_m = std::max(result_.max_m, e.norm());
    ++result_.steps;
  }

  RunOptions o_;
  SensorConfig sensors_;
  lio::testing::SyntheticWorld world_;
  BoxScene scene_;
  Camera camera_;
  lio::LioEstimator lio_;
  std::unique_ptr<SparseDirectUpdater> sd_;
  std::vector<LidarScan> waiting_;
  std::vector<lio::RawPoint> points_;
  RunResult result_;
  double sum_sq_ = 0.0;
  Eigen::Vector3d sum_axis_ = Eigen::Vector3d::Zero();
  std::vector<double> tau_, tau_true_, vio_ms_;
  double gain0_ = 1.0, patches_ = 0.0, rejected_ = 0.0;
};

/// A corridor along x whose end walls are beyond the LiDAR range: the LiDAR
/// pins y, z and the attitude but not the translation along x.
inline lio::testing::WorldOptions corridor_world() {
  lio::testing::WorldOptions w;
  w.room = {{-60.0, -2.5, -1.5}, {60.0, 2.5, 2.5}};
  w.obstacles.clear();
  return w;
}

}  // namespace hylivo::vio::testing
