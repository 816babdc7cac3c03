#pragma once
#include <hylivo/common/frame_stats.hpp>
#include <hylivo/common/types.hpp>

namespace hylivo::pipeline {

/// Where the estimator reports its results (the run folder, a test, the bench).
class OutputSink {
 public:
  virtual ~OutputSink() = default;
  /// One estimated IMU pose in the world frame per estimator step.
  virtual void on_pose(const StampedPose& pose) = 0;
  /// One row of frames.csv per estimator step.
  virtual void on_frame(const FrameStats& stats) = 0;
};

}  // namespace hylivo::pipeline
