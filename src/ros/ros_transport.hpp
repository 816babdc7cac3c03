#pragma once
// The only file that includes ROS headers. Debian's ROS1 message headers need
// C++17 (they use std::allocator<void>::rebind, gone in C++20), so this layer
// is compiled as C++17 and its interface uses standard types only; the node
// (C++20) decodes and encodes through it.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace hylivo::ros1 {

/// A pose for the publishers: stamp (ns), position, quaternion x y z w.
struct RosPose {
  std::int64_t stamp_ns = 0;
  double p[3] = {0, 0, 0};
  double q[4] = {0, 0, 0, 1};
};

/// One registered scan for sensor_msgs/PointCloud2: n points of x y z
/// (float), rgb (3 bytes each, or null: grey from the intensity) and intensity.
struct RosCloud {
  std::int64_t stamp_ns = 0;
  std::size_t size = 0;
  const float* xyz = nullptr;
  const std::uint8_t* rgb = nullptr;
  const float* intensity = nullptr;
};

class RosTransport {
 public:
  /// Message callback: datatype (e.g. "sensor_msgs/Imu") and the serialized bytes.
  using RawCallback = std::function<void(const std::string& datatype, const std::uint8_t* data, std::size_t size)>;

  /// ros::init and the publishers of `ns`/odometry, `ns`/path,
  /// `ns`/cloud_registered and /tf. Throws std::runtime_error when no master
  /// is reachable (its message names the master URI).
  RosTransport(const std::string& node_name, const std::string& ns, const std::string& world_frame,
               const std::string& body_frame);
  ~RosTransport();
  RosTransport(const RosTransport&) = delete;
  RosTransport& operator=(const RosTransport&) = delete;

  /// Subscribes to any message type on `topic`, delivered as raw bytes.
  void subscribe(const std::string& topic, int queue_size, RawCallback callback);
  /// nav_msgs/Odometry and the TF world -> body; the pose joins the path.
  void publish_pose(const RosPose& pose);
  /// nav_msgs/Path of every pose so far.
  void publish_path();
  void publish_cloud(const RosCloud& cloud);
  [[nodiscard]] bool cloud_wanted() const;  ///< someone subscribes to the scans

  [[nodiscard]] bool ok() const;  ///< false after Ctrl-C / shutdown
  /// Runs the callbacks that are due, waiting up to timeout_s for one.
  void spin_once(double timeout_s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hylivo::ros1
