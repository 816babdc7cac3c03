hylivo_library(lio
  SOURCES iterated_update.cpp imu_propagation.cpp scan_preprocess.cpp plane.cpp voxel_map.cpp
          lidar_update.cpp estimator.cpp
  PUBLIC_DEPS hylivo::common Eigen3::Eigen
  PRIVATE_DEPS TBB::tbb)

# Synthetic box-room world for tests and benchmarks (no dependency on src/sim).
hylivo_library(lio_testing
  SOURCES testing/synthetic_world.cpp testing/lio_driver.cpp
  PUBLIC_DEPS hylivo::lio)
target_include_directories(hylivo_lio_testing PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/testing/include)

hylivo_test(lio_manifold SOURCES tests/test_manifold.cpp tests/test_iterated_update.cpp DEPS hylivo::lio)
hylivo_test(lio_models SOURCES tests/test_lio_models.cpp DEPS hylivo::lio hylivo::lio_testing)
hylivo_test(lio_consistency SOURCES tests/test_lio_consistency.cpp DEPS hylivo::lio hylivo::lio_testing TIMEOUT 120)

hylivo_benchmark(lio SOURCES bench/bench_lio.cpp DEPS hylivo::lio hylivo::lio_testing TBB::tbb)

# The motion onset end to end (simulated hall, bag reader, pipeline; a few seconds):
# modules above this one, linked by name at generate time.
if(EXISTS ${PROJECT_SOURCE_DIR}/src/sim/CMakeLists.txt AND EXISTS ${PROJECT_SOURCE_DIR}/src/pipeline/CMakeLists.txt
   AND EXISTS ${PROJECT_SOURCE_DIR}/src/eval/CMakeLists.txt)
  hylivo_test(lio_onset
    SOURCES tests/test_lio_onset.cpp
    DEPS hylivo::pipeline hylivo::sim hylivo::eval hylivo::io
    TIMEOUT 180)
endif()
