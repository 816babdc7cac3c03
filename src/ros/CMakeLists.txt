# The ROS1 node of `hylivo ros`, built only where Debian's roscpp and message
# packages are installed (deps/optional/ros.txt; `./hylivo ros` installs them).
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(HYLIVO_ROSCPP QUIET IMPORTED_TARGET roscpp topic_tools)
endif()
find_path(HYLIVO_NAV_MSGS_INCLUDE nav_msgs/Odometry.h)
find_path(HYLIVO_TF2_MSGS_INCLUDE tf2_msgs/TFMessage.h)
if(NOT (HYLIVO_ROSCPP_FOUND AND HYLIVO_NAV_MSGS_INCLUDE AND HYLIVO_TF2_MSGS_INCLUDE))
  message(STATUS "hylivo: ROS1 node not built (roscpp, topic_tools, nav_msgs or tf2_msgs missing; ./hylivo ros installs them)")
  return()
endif()
message(STATUS "hylivo: ROS1 node enabled")

hylivo_library(ros
  SOURCES node.cpp ros_sink.cpp ros_transport.cpp
  PUBLIC_DEPS hylivo::pipeline
  PRIVATE_DEPS PkgConfig::HYLIVO_ROSCPP hylivo::io fmt::fmt)
# Debian's ROS1 message headers need C++17 (std::allocator<void>::rebind is gone in C++20).
set_source_files_properties(ros_transport.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17")

# Live against offline: roscore on a free port, rosbag play of a simulated bag.
if(HYLIVO_BUILD_TESTS)
  add_test(NAME ros.live_matches_offline
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tests/live_vs_offline.sh $<TARGET_FILE:hylivo> ${CMAKE_CURRENT_BINARY_DIR}/ros_test_out)
  set_tests_properties(ros.live_matches_offline PROPERTIES TIMEOUT 240 LABELS unit)
endif()
if(HYLIVO_BUILD_TESTS)
  add_test(NAME ros.cli_no_master COMMAND hylivo ros --config ${PROJECT_SOURCE_DIR}/config/subt_mrs_cave.yaml
           --out ${CMAKE_CURRENT_BINARY_DIR}/ros_test_out/no_master)
  set_tests_properties(ros.cli_no_master PROPERTIES ENVIRONMENT "ROS_MASTER_URI=http://127.0.0.1:1"
                       PASS_REGULAR_EXPRESSION "hylivo ros: error: no ROS master at http://127.0.0.1:1" TIMEOUT 60)
endif()
