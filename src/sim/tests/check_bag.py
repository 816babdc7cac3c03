"""Reads a simulated bag with Debian's ROS1 python rosbag and prints a JSON summary
(counts and types per topic, PointCloud2 fields, image encodings) for test_sim_sequence."""
import json
import sys

import rosbag


def main(path):
    out = {"topics": {}}
    with rosbag.Bag(path) as bag:
        info = bag.get_type_and_topic_info()
        for topic, t in info.topics.items():
            out["topics"][topic] = {"type": t.msg_type, "count": t.message_count}
        for topic, msg, stamp in bag.read_messages():
            kind = msg._type
            if kind == "sensor_msgs/PointCloud2" and "fields" not in out:
                out["fields"] = [f.name for f in msg.fields]
                out["points"] = msg.width * msg.height
            if kind == "livox_ros_driver/CustomMsg" and "livox_points" not in out:
                out["livox_points"] = msg.point_num
                out["livox_last_offset_ns"] = msg.points[-1].offset_time
            if kind == "sensor_msgs/Image" and "encoding" not in out:
                out["encoding"] = msg.encoding
                out["size"] = [msg.width, msg.height]
            if kind == "sensor_msgs/Imu" and "accel_z" not in out:
                out["accel_z"] = msg.linear_acceleration.z
    print(json.dumps(out))


if __name__ == "__main__":
    main(sys.argv[1])
