#include "scan_register.hpp"

#include <algorithm>
#include <cmath>

namespace hylivo::pipeline {

ScanRegister::ScanRegister(const Eigen::Matrix4d& T_imu_lidar, double blind_m, double max_range_m)
    : T_imu_lidar_(lio::Se3::from_matrix(T_imu_lidar)),
      blind2_(static_cast<float>(blind_m * blind_m)),
      max2_(static_cast<float>(max_range_m * max_range_m)) {}

void ScanRegister::add(const LidarScan& scan, TimeNs floor) {
  for (const LidarPoint& p : scan.points) {
    const TimeNs t = scan.stamp + p.offset_ns;
    if (t <= floor) continue;
    const Eigen::Vector3f v(p.x, p.y, p.z);
    const float r2 = v.squaredNorm();
    if (!std::isfinite(r2) || r2 < blind2_ || r2 > max2_) continue;
    pending_.push_back({v, p.intensity, t});
  }
}

RegisteredScan ScanRegister::take(TimeNs t_prev, const lio::Se3& T_prev, TimeNs t, const lio::Se3& T_now) {
  world_.clear();
  intensity_.clear();
  keep_.clear();
  const Eigen::Vector3d dphi = lio::log_so3(T_prev.R.transpose() * T_now.R);
  const double span = std::max<double>(1.0, static_cast<double>(t - t_prev));
  TimeNs cached = -1;
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f trans = Eigen::Vector3f::Zero();
  for (const Return& r : pending_) {
    if (r.t > t) {
      keep_.push_back(r);
      continue;
    }
    if (r.t != cached) {  // the returns of one firing share a time
      cached = r.t;
      const double s = std::clamp(static_cast<double>(r.t - t_prev) / span, 0.0, 1.0);
      const lio::Se3 T_world_imu{T_prev.R * lio::exp_so3(s * dphi), T_prev.t + s * (T_now.t - T_prev.t)};
      const lio::Se3 T_world_lidar = T_world_imu * T_imu_lidar_;
      R = T_world_lidar.R.cast<float>();
      trans = T_world_lidar.t.cast<float>();
    }
    world_.push_back(R * r.p + trans);
    intensity_.push_back(r.intensity);
  }
  pending_.swap(keep_);
  RegisteredScan out;
  out.stamp = t;
  out.pose.stamp = t;
  out.pose.q_world_body = Eigen::Quaterniond(T_now.R).normalized();
  out.pose.p_world_body = T_now.t;
  out.points_world = &world_;
  out.intensity = &intensity_;
  return out;
}

}  // namespace hylivo::pipeline
