#pragma once
// A textured ground plane (z = 0) seen by a down-looking pinhole camera
// (camera = IMU frame), with a dense LiDAR sampling of the plane: enough to
// drive the hybrid updater without the simulator.
#include <cmath>
#include <random>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hylivo/common/calibration.hpp>
#include <hylivo/common/types.hpp>
#include <hylivo/lio/state.hpp>
#include <hylivo/lio/visual_updater.hpp>

namespace hylivo::hybrid::testing {

class PlaneScene {
 public:
  static constexpr double kTexelsPerMeter = 100.0;
  static constexpr double kX0 = -4.0, kY0 = -4.0;  ///< texture origin (m)
  static constexpr double kHeight = 3.0;           ///< camera height (m)

  PlaneScene() {
    texture_ = cv::Mat(900, 1200, CV_8UC1, cv::Scalar(128));
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> x(0, texture_.cols - 1), y(0, texture_.rows - 1), size(4, 30), gray(20, 235);
    for (int i = 0; i < 6000; ++i) {
      const cv::Point p(x(rng), y(rng));
      cv::rectangle(texture_, cv::Rect(p.x, p.y, size(rng), size(rng)), cv::Scalar(gray(rng)), cv::FILLED);
    }
    cv::GaussianBlur(texture_, texture_, cv::Size(3, 3), 0.8);
    sensors_.camera.width = 640;
    sensors_.camera.height = 480;
    sensors_.camera.fx = sensors_.camera.fy = 400.0;
    sensors_.camera.cx = 319.5;
    sensors_.camera.cy = 239.5;
    sensors_.lidar.T_imu_lidar.setIdentity();
    sensors_.camera.T_cam_lidar.setIdentity();
  }

  [[nodiscard]] const SensorConfig& sensors() const { return sensors_; }

  /// The true IMU (= camera) pose at time t: looking down, moving along x
  /// at 1 m/s with a slow yaw.
  [[nodiscard]] lio::State truth(double t) const {
    lio::State s;
    s.stamp = from_seconds(t);
    const Eigen::Matrix3d down = Eigen::Vector3d(1.0, -1.0, -1.0).asDiagonal();
    s.R_world_imu = Eigen::AngleAxisd(0.05 * t, Eigen::Vector3d::UnitZ()).toRotationMatrix() * down;
    s.p_world_imu = Eigen::Vector3d(1.0 * t, 0.2 * std::sin(t), kHeight);
    s.inv_exposure = 1.0;
    s.P.setZero();
    s.P.diagonal().segment<3>(lio::kRot).setConstant(1e-4);
    s.P.diagonal().segment<3>(lio::kPos).setConstant(1e-2);
    s.P(lio::kExp, lio::kExp) = 1e-2;
    s.P.diagonal().tail<12>().setConstant(1e-4);
    return s;
  }

  [[nodiscard]] ImageFrame render(const lio::State& pose, TimeNs stamp) const {
    ImageFrame f;
    f.stamp = stamp;
    f.image = cv::Mat(480, 640, CV_8UC1);
    const auto& c = sensors_.camera;
    for (int v = 0; v < f.image.rows; ++v) {
      for (int u = 0; u < f.image.cols; ++u) {
        const Eigen::Vector3d ray = pose.R_world_imu * Eigen::Vector3d((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
        const double s = -pose.p_world_imu.z() / ray.z();
        const Eigen::Vector3d p = pose.p_world_imu + s * ray;
        f.image.at<unsigned char>(v, u) = sample(p.x(), p.y());
      }
    }
    return f;
  }

  /// LiDAR returns on the plane below the camera, on a `spacing` grid.
  void scan(const lio::State& pose, double spacing) {
    points_.clear();
    normals_.clear();
    on_plane_.clear();
    for (double x = pose.p_world_imu.x() - 3.5; x <= pose.p_world_imu.x() + 3.5; x += spacing) {
      for (double y = pose.p_world_imu.y() - 3.0; y <= pose.p_world_imu.y() + 3.0; y += spacing) {
        points_.emplace_back(std::round(x / spacing) * spacing, std::round(y / spacing) * spacing, 0.0);
        normals_.emplace_back(0.0, 0.0, 1.0);
        on_plane_.push_back(1);
      }
    }
  }

  [[nodiscard]] lio::LidarFrameContext context(TimeNs stamp) const {
    lio::LidarFrameContext ctx;
    ctx.stamp = stamp;
    ctx.points_world = &points_;
    ctx.normals_world = &normals_;
    ctx.on_plane = &on_plane_;
    return ctx;
  }

 private:
  [[nodiscard]] unsigned char sample(double x, double y) const {
    const double tx = (x - kX0) * kTexelsPerMeter;
    const double ty = (y - kY0) * kTexelsPerMeter;
    if (tx < 0 || ty < 0 || tx >= texture_.cols - 1 || ty >= texture_.rows - 1) return 128;
    const int ix = static_cast<int>(tx), iy = static_cast<int>(ty);
    const double ax = tx - ix, ay = ty - iy;
    const auto at = [&](int r, int c) { return static_cast<double>(texture_.at<unsigned char>(r, c)); };
    const double top = (1 - ax) * at(iy, ix) + ax * at(iy, ix + 1);
    const double bottom = (1 - ax) * at(iy + 1, ix) + ax * at(iy + 1, ix + 1);
    return static_cast<unsigned char>(std::lround((1 - ay) * top + ay * bottom));
  }

  cv::Mat texture_;
  SensorConfig sensors_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<unsigned char> on_plane_;
};

}  // namespace hylivo::hybrid::testing
