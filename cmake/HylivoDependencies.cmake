# All dependencies are Debian 12 packages (deps/debian-packages.txt); only
# imported targets are used. Nothing is downloaded at configure time.
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d dnn)
find_package(yaml-cpp REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(CURL REQUIRED)  # hylivo models fetch (libcurl4-openssl-dev)
if(HYLIVO_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(HYLIVO_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# OpenCV's CMake config exports plain variables; wrap them in one target.
if(NOT TARGET hylivo_deps::opencv)
  add_library(hylivo_deps::opencv INTERFACE IMPORTED)
  target_include_directories(hylivo_deps::opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(hylivo_deps::opencv INTERFACE ${OpenCV_LIBS})
endif()

# Debian's ROS1 bag library (no ROS runtime). Its pkg-config file needs
# pluginlib.pc, which Debian does not ship, so the target is assembled here.
# Debian installs the ROS 2 style headers of pluginlib & co. one level deeper.
find_path(HYLIVO_ROSBAG_INCLUDE rosbag/bag.h REQUIRED)
find_library(HYLIVO_ROSBAG_STORAGE rosbag_storage REQUIRED)
find_library(HYLIVO_ROSLZ4 roslz4 REQUIRED)
find_library(HYLIVO_ROSTIME rostime REQUIRED)
find_library(HYLIVO_CPP_COMMON cpp_common REQUIRED)
find_library(HYLIVO_ROSCPP_SERIALIZATION roscpp_serialization REQUIRED)
find_library(HYLIVO_CONSOLE_BRIDGE console_bridge REQUIRED)
find_package(Boost REQUIRED COMPONENTS filesystem)
if(NOT TARGET hylivo_deps::rosbag)
  add_library(hylivo_deps::rosbag INTERFACE IMPORTED)
  target_include_directories(hylivo_deps::rosbag SYSTEM INTERFACE
    ${HYLIVO_ROSBAG_INCLUDE}
    /usr/include/pluginlib /usr/include/class_loader /usr/include/rcpputils
    /usr/include/rcutils /usr/include/ament_index_cpp)
  target_link_libraries(hylivo_deps::rosbag INTERFACE
    ${HYLIVO_ROSBAG_STORAGE} ${HYLIVO_ROSLZ4} ${HYLIVO_ROSTIME} ${HYLIVO_CPP_COMMON}
    ${HYLIVO_ROSCPP_SERIALIZATION} ${HYLIVO_CONSOLE_BRIDGE} Boost::filesystem)
endif()
