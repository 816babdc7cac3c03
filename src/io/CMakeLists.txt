find_package(BZip2 REQUIRED)

set(HYLIVO_IO_SOURCES
  trajectory_io.cpp geodesy.cpp navsat_enu.cpp message_definitions.cpp ros_serialize.cpp bag_writer.cpp
  bag_scanner.cpp bz2_decoder.cpp chunk_prefetcher.cpp bag_reader.cpp decode_basic.cpp decode_image.cpp decode_pointcloud2.cpp decode_lidar_packets.cpp
  stream_checks.cpp sensor_stream.cpp bag_info.cpp point_cloud_file.cpp)

hylivo_library(io
  SOURCES ${HYLIVO_IO_SOURCES}
  PUBLIC_DEPS hylivo::common hylivo_deps::opencv
  PRIVATE_DEPS hylivo_deps::rosbag fmt::fmt BZip2::BZip2)

find_package(Threads REQUIRED)
target_link_libraries(hylivo_io PRIVATE Threads::Threads)

hylivo_test(io
  SOURCES tests/test_trajectory_io.cpp tests/test_bag_writer.cpp tests/test_decoders.cpp tests/test_sensor_stream.cpp tests/test_bad_input.cpp tests/test_python_bags.cpp tests/test_bag_info.cpp
    tests/test_bag_reader.cpp tests/test_bz2_decoder.cpp
  DEPS hylivo::io hylivo_deps::rosbag BZip2::BZip2
  TIMEOUT 120)

# The presets in config/ load with the pipeline's config reader.
hylivo_test(io_presets SOURCES tests/test_presets.cpp DEPS hylivo::pipeline TIMEOUT 60)

# The same io sources built with AddressSanitizer + UndefinedBehaviorSanitizer,
# for the randomized corruption test that runs in the normal test suite.
if(HYLIVO_BUILD_TESTS)
  set(HYLIVO_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_library(hylivo_io_asan STATIC ${HYLIVO_IO_SOURCES})
  target_include_directories(hylivo_io_asan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hylivo_io_asan PUBLIC hylivo::common hylivo_deps::opencv PRIVATE hylivo_deps::rosbag fmt::fmt BZip2::BZip2 Threads::Threads)
  target_compile_options(hylivo_io_asan PRIVATE ${HYLIVO_SANITIZE} -O1 -g)
  target_link_options(hylivo_io_asan PUBLIC -fsanitize=address,undefined)
  hylivo_warnings(hylivo_io_asan)
  hylivo_test(io_fuzz SOURCES tests/test_fuzz.cpp DEPS hylivo_io_asan TIMEOUT 120)
  target_compile_options(test_io_fuzz PRIVATE ${HYLIVO_SANITIZE} -O1 -g)
endif()

hylivo_benchmark(io SOURCES bench/bench_io.cpp DEPS hylivo::io BZip2::BZip2)
