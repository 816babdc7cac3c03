#pragma once
#include <vector>

#include <Eigen/Core>

#include <hylivo/common/frame_stats.hpp>
#include <hylivo/common/types.hpp>

namespace hylivo::pipeline {

/// The LiDAR returns of one estimator step (those of (previous step, stamp]) in
/// the world frame, each moved with the estimated IMU pose interpolated at its
/// time between the previous step's and this step's posterior.
struct RegisteredScan {
  TimeNs stamp = 0;
  StampedPose pose;  ///< T_world_imu after this step's updates
  const std::vector<Eigen::Vector3f>* points_world = nullptr;
  const std::vector<float>* intensity = nullptr;  ///< per point
  const ImageFrame* image = nullptr;              ///< the step's image; nullptr for a LiDAR-only step
};

/// Where the estimator reports its results (the run folder, a test, the bench).
class OutputSink {
 public:
  virtual ~OutputSink() = default;
  /// One estimated IMU pose in the world frame per estimator step.
  virtual void on_pose(const StampedPose& pose) = 0;
  /// One row of frames.csv per estimator step.
  virtual void on_frame(const FrameStats& stats) = 0;
  /// Whether this sink takes registered scans (the pipeline registers the raw
  /// returns only for a sink that does).
  [[nodiscard]] virtual bool wants_scans() const { return false; }
  /// One registered scan per estimator step, before on_pose() of that step.
  virtual void on_scan(const RegisteredScan& /*scan*/) {}
};

}  // namespace hylivo::pipeline
