find_package(BZip2 REQUIRED)

set(HYLIVO_IO_SOURCES
  trajectory_io.cpp geodesy.cpp navsat_enu.cpp message_definitions.cpp ros_serialize.cpp bag_writer.cpp
  bag_scanner.cpp bag_reader.cpp decode_basic.cpp decode_image.cpp decode_pointcloud2.cpp decode_lidar_packets.cpp
  stream_checks.cpp sensor_stream.cpp)

hylivo_library(io
  SOURCES ${HYLIVO_IO_SOURCES}
  PUBLIC_DEPS hylivo::common hylivo_deps::opencv
  PRIVATE_DEPS hylivo_deps::rosbag fmt::fmt BZip2::BZip2)

hylivo_test(io
  SOURCES tests/test_trajectory_io.cpp tests/test_bag_writer.cpp tests/test_decoders.cpp tests/test_sensor_stream.cpp tests/test_bad_input.cpp tests/test_python_bags.cpp
  DEPS hylivo::io
  TIMEOUT 120)
