#pragma once
// The estimator pipeline: takes time-ordered sensor messages, groups them by
// camera time (the LiDAR stream is split at each image stamp, FAST-LIVO2's
// scheme), runs predict → undistort → LIO update → camera update, and reports
// poses and per-step statistics to a sink. Deterministic: the same messages in
// the same order give the same output.
#include <memory>

#include <hylivo/common/frame_stats.hpp>
#include <hylivo/common/types.hpp>
#include <hylivo/io/sensor_stream.hpp>
#include <hylivo/pipeline/config.hpp>
#include <hylivo/pipeline/output_sink.hpp>

namespace hylivo::pipeline {

class Odometry {
 public:
  /// Throws hylivo::Error(kModelMissing) when the frontend's weights are missing.
  Odometry(const Config& config, OutputSink& sink);
  ~Odometry();
  Odometry(const Odometry&) = delete;
  Odometry& operator=(const Odometry&) = delete;

  /// Feeds one message (in time order). Throws hylivo::Error(kBadData) for time
  /// going backwards beyond tolerance, kDiverged when the filter diverged.
  /// An image's pixels are shared, not copied: they are read later, and by the
  /// feature-extraction thread (run.overlap_extraction), so the caller must not
  /// write into a pushed image's buffer (give each image its own, as
  /// io::SensorStream does).
  void push(const io::SensorMessage& message);
  /// Processes whatever is still buffered at the end of the input.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hylivo::pipeline
