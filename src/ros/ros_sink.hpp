#pragma once
// The OutputSink of the live node: writes the run folder (as `hylivo run`)
// and publishes each step through the transport: nav_msgs/Odometry (IMU pose
// in the world frame) with the TF world -> body, nav_msgs/Path (every n-th
// step), and the registered scan (the step's voxels of the map, coloured
// where an image saw them; the raw registered returns with run.map: none).
#include <hylivo/pipeline/run_folder.hpp>
#include <hylivo/ros/node.hpp>

#include "ros_transport.hpp"

namespace hylivo::ros1 {

class RosSink final : public pipeline::OutputSink {
 public:
  /// With a map, the step's voxels are published from the map's thread as it takes them.
  RosSink(RosTransport& transport, const NodeOptions& options, pipeline::RunFolder& folder);
  ~RosSink() override { folder_.end_map_scans(); }
  RosSink(const RosSink&) = delete;
  RosSink& operator=(const RosSink&) = delete;

  void on_pose(const StampedPose& pose) override;
  void on_frame(const FrameStats& stats) override { folder_.on_frame(stats); }
  [[nodiscard]] bool wants_scans() const override { return true; }
  void on_scan(const pipeline::RegisteredScan& scan) override;
  [[nodiscard]] std::size_t steps() const { return steps_; }

 private:
  RosTransport& transport_;
  NodeOptions options_;
  pipeline::RunFolder& folder_;
  std::size_t steps_ = 0;
};

}  // namespace hylivo::ros1
