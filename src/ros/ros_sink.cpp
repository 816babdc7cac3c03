#include "ros_sink.hpp"

namespace hylivo::ros1 {

namespace {
void publish(RosTransport& transport, TimeNs stamp, const io::PointCloud& voxels) {
  RosCloud c;
  c.stamp_ns = stamp;
  c.size = voxels.size();
  c.xyz = voxels.xyz.empty() ? nullptr : voxels.xyz.front().data();
  c.rgb = voxels.has_colour() ? voxels.rgb.front().data() : nullptr;
  c.intensity = voxels.intensity.empty() ? nullptr : voxels.intensity.data();
  transport.publish_cloud(c);
}
}  // namespace

RosSink::RosSink(RosTransport& transport, const NodeOptions& options, pipeline::RunFolder& folder)
    : transport_(transport), options_(options), folder_(folder) {
  if (folder_.has_map()) {
    folder_.on_map_scan([this](TimeNs stamp, const pipeline::MapBuilder& map) {
      if (transport_.cloud_wanted()) publish(transport_, stamp, map.last_scan());
    });
  }
}

void RosSink::on_pose(const StampedPose& pose) {
  folder_.on_pose(pose);
  RosPose p;
  p.stamp_ns = pose.stamp;
  for (int i = 0; i < 3; ++i) p.p[i] = pose.p_world_body(i);
  p.q[0] = pose.q_world_body.x();
  p.q[1] = pose.q_world_body.y();
  p.q[2] = pose.q_world_body.z();
  p.q[3] = pose.q_world_body.w();
  transport_.publish_pose(p);
  if (options_.path_every <= 1 || steps_ % static_cast<std::size_t>(options_.path_every) == 0) {
    transport_.publish_path();
  }
  ++steps_;
}

void RosSink::on_scan(const pipeline::RegisteredScan& scan) {
  folder_.on_scan(scan);  // with a map, published from the map's thread
  if (folder_.has_map() || !transport_.cloud_wanted()) return;
  RosCloud c;  // run.map: none: the raw registered returns
  c.stamp_ns = scan.stamp;
  c.size = scan.points_world->size();
  c.xyz = c.size > 0 ? scan.points_world->front().data() : nullptr;
  c.intensity = c.size > 0 ? scan.intensity->data() : nullptr;
  transport_.publish_cloud(c);
}

}  // namespace hylivo::ros1
