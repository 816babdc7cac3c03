#pragma once
// The ROS1 message types hylivo reads and writes: datatype, md5 and full
// definition text (what a bag's connection record carries).
#include <string>

namespace hylivo::io {

struct MessageType {
  std::string datatype;    ///< e.g. "sensor_msgs/Imu"
  std::string md5;         ///< ROS md5 of the definition
  std::string definition;  ///< full text with dependent types ("=====\nMSG: ..." sections)
};

namespace msg {
extern const MessageType kImu;
extern const MessageType kPointCloud2;
extern const MessageType kImage;
extern const MessageType kCompressedImage;
extern const MessageType kNavSatFix;
extern const MessageType kLivoxCustom;   ///< livox_ros_driver/CustomMsg
extern const MessageType kLivox2Custom;  ///< livox_ros_driver2/CustomMsg
extern const MessageType kVelodyneScan;  ///< velodyne_msgs/VelodyneScan
}  // namespace msg

}  // namespace hylivo::io
