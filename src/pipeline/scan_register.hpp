#pragma once
// The raw LiDAR returns of each estimator step, registered in the world frame
// for the map and the ROS node (OutputSink::on_scan). Kept apart from the
// estimator's own scan buffers: the estimator is unchanged whether or not a
// sink takes scans. A return at time t is moved with the IMU pose interpolated
// at t between the previous step's posterior and this step's (geodesic on
// SO(3), linear in position): the estimator's poses, not a second estimate.
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/types.hpp>
#include <hylivo/lio/manifold.hpp>
#include <hylivo/pipeline/output_sink.hpp>

namespace hylivo::pipeline {

class ScanRegister {
 public:
  /// Returns closer than blind_m or farther than max_range_m are left out (as the estimator does).
  ScanRegister(const Eigen::Matrix4d& T_imu_lidar, double blind_m, double max_range_m);

  /// Buffers the returns of `scan` later than `floor` (the time the estimator is at).
  void add(const LidarScan& scan, TimeNs floor);
  /// Registers the buffered returns up to t with the poses of the previous step
  /// (T_world_imu at t_prev) and of this one (at t); the others stay buffered.
  /// The result is valid until the next call.
  [[nodiscard]] RegisteredScan take(TimeNs t_prev, const lio::Se3& T_prev, TimeNs t, const lio::Se3& T_now);

 private:
  struct Return {
    Eigen::Vector3f p;  ///< LiDAR frame
    float intensity;
    TimeNs t;
  };
  lio::Se3 T_imu_lidar_;
  float blind2_, max2_;
  std::vector<Return> pending_, keep_;
  std::vector<Eigen::Vector3f> world_;
  std::vector<float> intensity_;
};

}  // namespace hylivo::pipeline
