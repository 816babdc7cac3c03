#pragma once
// The LiDAR-inertial core of hylivo: one ESIKF state, the IMU buffer, the
// probabilistic voxel map. The pipeline calls, per estimator step at time t:
//   predict(t)  — midpoint IMU propagation (imu_propagation.hpp)
//   update(points, stats) — undistort to t, downsample, iterated point-to-plane
//                 update (lidar_update.hpp), map update, degeneracy figures
// and then hands context() and state() to the camera step.
#include <vector>

#include <hylivo/common/calibration.hpp>
#include <hylivo/common/frame_stats.hpp>
#include <hylivo/lio/config.hpp>
#include <hylivo/lio/imu_propagation.hpp>
#include <hylivo/lio/lidar_update.hpp>
#include <hylivo/lio/scan_preprocess.hpp>
#include <hylivo/lio/visual_updater.hpp>
#include <hylivo/lio/voxel_map.hpp>

namespace hylivo::lio {

/// Per-step eigenvalues of the LiDAR information (how well the scan pins each
/// direction) and the weakest position direction.
struct Degeneracy {
  Eigen::Vector3d eig_pos = Eigen::Vector3d::Zero();  ///< ascending
  Eigen::Vector3d eig_rot = Eigen::Vector3d::Zero();
  Eigen::Vector3d weak_dir = Eigen::Vector3d::Zero();
};
Degeneracy degeneracy_of(const Matrix6d& info);

class LioEstimator {
 public:
  LioEstimator(const LioConfig& config, const SensorConfig& sensors);
  ~LioEstimator();
  LioEstimator(const LioEstimator&) = delete;
  LioEstimator& operator=(const LioEstimator&) = delete;

  /// Buffers one IMU sample (time order; the caller rejects older ones). The
  /// first `init_imu_samples` samples initialise the state (sensor at rest).
  void add_imu(const ImuSample& sample);
  [[nodiscard]] bool initialized() const { return initialized_; }
  /// Time of the newest IMU sample (−1 before any).
  [[nodiscard]] TimeNs imu_time() const { return imu_.empty() ? last_imu_.stamp : imu_.back().stamp; }

  /// Propagates the state to t (≥ the state's stamp).
  void predict(TimeNs t);
  /// LiDAR step at the state's stamp with the raw returns of (previous step, t].
  /// Throws Error(kDiverged) when the filter diverged and cannot recover.
  void update(const std::vector<RawPoint>& points, FrameStats& stats);

  [[nodiscard]] const State& state() const { return x_; }
  State& state() { return x_; }
  [[nodiscard]] LidarFrameContext context() const;
  [[nodiscard]] const VoxelMap& map() const { return map_; }

 private:
  void prepare_points(const std::vector<RawPoint>& points, FrameStats& stats);
  void lidar_update(FrameStats& stats);
  void update_map(FrameStats& stats);
  void check_divergence(const State& prior);
  void drop_old_imu();

  LioConfig config_;
  SensorConfig sensors_;
  Se3 T_imu_lidar_;
  StaticInitializer init_;
  ImuPropagator propagator_;
  VoxelMap map_;
  LidarMeasurement measurement_;
  VoxelDownsampler downsampler_;
  State x_;
  bool initialized_ = false;
  bool map_started_ = false;
  int rejected_in_a_row_ = 0;
  Eigen::Vector3d map_center_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_insert_p_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d last_insert_R_ = Eigen::Matrix3d::Identity();
  bool map_inserted_ = false;
  std::vector<ImuSample> imu_;
  ImuSample last_imu_{-1, {}, {}};
  // Scan buffers, reused across steps.
  std::vector<RawPoint> filtered_;
  std::vector<Eigen::Vector3d> undistorted_;
  std::vector<Eigen::Vector3d> down_lidar_;
  std::vector<Eigen::Vector3d> body_;
  std::vector<Eigen::Matrix3d> body_cov_;
  std::vector<PointWithCov> world_with_cov_;
  std::vector<Eigen::Vector3d> world_;
};

}  // namespace hylivo::lio
