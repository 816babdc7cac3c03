set(HYLIVO_IO_SOURCES
  trajectory_io.cpp geodesy.cpp message_definitions.cpp ros_serialize.cpp bag_writer.cpp)

hylivo_library(io
  SOURCES ${HYLIVO_IO_SOURCES}
  PUBLIC_DEPS hylivo::common hylivo_deps::opencv
  PRIVATE_DEPS hylivo_deps::rosbag fmt::fmt)

hylivo_test(io
  SOURCES tests/test_trajectory_io.cpp tests/test_bag_writer.cpp
  DEPS hylivo::io
  TIMEOUT 120)
