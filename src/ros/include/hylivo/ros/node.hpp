#pragma once
// The live ROS1 node of `hylivo ros`: subscribes to the config's IMU, LiDAR and
// camera topics, decodes each message with the same decoders as `hylivo run`
// (hylivo/io/decoders.hpp, any supported type), feeds pipeline::Odometry, and
// publishes what each step estimates (ros_sink.hpp). The run folder is written
// as by `hylivo run`. Needs a running ROS master (roscore).
#include <cstddef>
#include <map>
#include <string>
#include <vector>

#include <hylivo/pipeline/config.hpp>
#include <hylivo/pipeline/run_folder.hpp>

namespace hylivo::ros1 {

struct NodeOptions {
  std::string world_frame = "world";  ///< frame of the published poses, path and scans
  std::string body_frame = "body";    ///< the IMU frame (TF child)
  std::string ns = "/hylivo";         ///< namespace of the published topics
  std::string node_name = "hylivo";
  double idle_exit_s = 0.0;           ///< stop after this long without any message once data came (0: never)
  int queue_size = 2000;              ///< subscriber queues (messages held while a step runs)
  int path_every = 10;                ///< publish the Path every n-th step (it grows with the run)
};

/// What the node received, per topic, and what it skipped.
struct TopicCounts {
  std::size_t received = 0;
  std::size_t decoded = 0;
  std::size_t late = 0;       ///< stamp not after the previous message's on the topic: skipped
  std::size_t malformed = 0;  ///< could not be decoded: skipped
  std::size_t missing = 0;    ///< gaps in header.seq (messages lost before they reached the node)
};

struct NodeReport {
  std::map<std::string, TopicCounts> topics;
  std::size_t steps = 0;
  std::vector<std::string> warnings;
  TimeNs first_stamp = 0, last_stamp = 0;
};

/// Runs until ROS shuts down (Ctrl-C, rosnode kill) or idle_exit_s passes
/// without messages; then processes what is buffered. Throws hylivo::Error:
/// kUsage when no master is reachable, kDiverged / kModelMissing / kConfig from
/// the pipeline. The report is filled as far as the run came.
void run_node(const pipeline::Config& config, const NodeOptions& options, pipeline::RunFolder& folder,
              NodeReport& report);

}  // namespace hylivo::ros1
