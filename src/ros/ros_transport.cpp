// Compiled as C++17 (see ros_transport.hpp).
#include "ros_transport.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_msgs/TFMessage.h>
#include <topic_tools/shape_shifter.h>

namespace hylivo::ros1 {

namespace {
ros::Time ros_time(std::int64_t ns) {
  ros::Time t;
  t.fromNSec(static_cast<std::uint64_t>(ns));
  return t;
}

sensor_msgs::PointField float_field(const char* name, std::uint32_t offset) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = sensor_msgs::PointField::FLOAT32;
  f.count = 1;
  return f;
}
}  // namespace

struct RosTransport::Impl {
  std::unique_ptr<ros::NodeHandle> nh;
  ros::Publisher odometry, path, cloud, tf;
  std::vector<ros::Subscriber> subscribers;
  std::vector<std::uint8_t> bytes;
  nav_msgs::Path path_msg;
  std::string world_frame, body_frame;
};

RosTransport::RosTransport(const std::string& node_name, const std::string& ns, const std::string& world_frame,
                           const std::string& body_frame)
    : impl_(std::make_unique<Impl>()) {
  int argc = 1;
  std::string program = node_name;
  char* argv[] = {program.data(), nullptr};
  ros::init(argc, argv, node_name);  // Ctrl-C shuts the node down: the run then ends cleanly
  if (!ros::master::check()) {
    throw std::runtime_error("no ROS master at " + ros::master::getURI() +
                             "; start one with 'roscore' (or set ROS_MASTER_URI)");
  }
  auto& s = *impl_;
  s.nh = std::make_unique<ros::NodeHandle>();
  s.world_frame = world_frame;
  s.body_frame = body_frame;
  s.odometry = s.nh->advertise<nav_msgs::Odometry>(ns + "/odometry", 100);
  s.path = s.nh->advertise<nav_msgs::Path>(ns + "/path", 2, true);
  s.cloud = s.nh->advertise<sensor_msgs::PointCloud2>(ns + "/cloud_registered", 10);
  s.tf = s.nh->advertise<tf2_msgs::TFMessage>("/tf", 100);
  s.path_msg.header.frame_id = world_frame;
}

RosTransport::~RosTransport() {
  impl_->subscribers.clear();
  impl_->nh.reset();
}

void RosTransport::subscribe(const std::string& topic, int queue_size, RawCallback callback) {
  Impl* s = impl_.get();
  boost::function<void(const topic_tools::ShapeShifter::ConstPtr&)> f =
      [s, callback](const topic_tools::ShapeShifter::ConstPtr& m) {
        s->bytes.resize(m->size());
        ros::serialization::OStream out(s->bytes.data(), static_cast<std::uint32_t>(s->bytes.size()));
        m->write(out);
        callback(m->getDataType(), s->bytes.data(), s->bytes.size());
      };
  s->subscribers.push_back(s->nh->subscribe<topic_tools::ShapeShifter>(
      topic, static_cast<std::uint32_t>(std::max(1, queue_size)), f, ros::VoidConstPtr(),
      ros::TransportHints().tcpNoDelay()));
}

void RosTransport::publish_pose(const RosPose& p) {
  auto& s = *impl_;
  nav_msgs::Odometry odo;
  odo.header.stamp = ros_time(p.stamp_ns);
  odo.header.frame_id = s.world_frame;
  odo.child_frame_id = s.body_frame;
  odo.pose.pose.position.x = p.p[0];
  odo.pose.pose.position.y = p.p[1];
  odo.pose.pose.position.z = p.p[2];
  odo.pose.pose.orientation.x = p.q[0];
  odo.pose.pose.orientation.y = p.q[1];
  odo.pose.pose.orientation.z = p.q[2];
  odo.pose.pose.orientation.w = p.q[3];
  s.odometry.publish(odo);

  geometry_msgs::TransformStamped t;
  t.header = odo.header;
  t.child_frame_id = s.body_frame;
  t.transform.translation.x = p.p[0];
  t.transform.translation.y = p.p[1];
  t.transform.translation.z = p.p[2];
  t.transform.rotation = odo.pose.pose.orientation;
  tf2_msgs::TFMessage tf;
  tf.transforms.push_back(t);
  s.tf.publish(tf);

  geometry_msgs::PoseStamped ps;
  ps.header = odo.header;
  ps.pose = odo.pose.pose;
  s.path_msg.poses.push_back(ps);
  s.path_msg.header.stamp = odo.header.stamp;
}

void RosTransport::publish_path() { impl_->path.publish(impl_->path_msg); }

bool RosTransport::cloud_wanted() const { return impl_->cloud.getNumSubscribers() > 0; }

void RosTransport::publish_cloud(const RosCloud& c) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = ros_time(c.stamp_ns);
  m.header.frame_id = impl_->world_frame;
  m.height = 1;
  m.width = static_cast<std::uint32_t>(c.size);
  // x y z rgb intensity, float32 each; rgb packed 0x00RRGGBB as PCL and RViz read it.
  m.fields = {float_field("x", 0), float_field("y", 4), float_field("z", 8), float_field("rgb", 12),
              float_field("intensity", 16)};
  m.point_step = 20;
  m.row_step = m.point_step * m.width;
  m.is_dense = true;
  m.data.resize(m.row_step);
  for (std::size_t i = 0; i < c.size; ++i) {
    std::uint8_t* p = &m.data[i * m.point_step];
    std::memcpy(p, c.xyz + 3 * i, 12);
    const float intensity = c.intensity != nullptr ? c.intensity[i] : 0.F;
    std::uint32_t rgb;
    if (c.rgb != nullptr) {
      rgb = (std::uint32_t{c.rgb[3 * i]} << 16) | (std::uint32_t{c.rgb[3 * i + 1]} << 8) | c.rgb[3 * i + 2];
    } else {
      const auto g = static_cast<std::uint32_t>(std::clamp(intensity, 0.F, 255.F));
      rgb = (g << 16) | (g << 8) | g;
    }
    std::memcpy(p + 12, &rgb, 4);
    std::memcpy(p + 16, &intensity, 4);
  }
  impl_->cloud.publish(m);
}

bool RosTransport::ok() const { return ros::ok(); }

void RosTransport::spin_once(double timeout_s) {
  ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(timeout_s));
}

}  // namespace hylivo::ros1
