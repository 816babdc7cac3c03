# The simulator links only the modules below it (common, config, io). The
# `hylivo run` config it writes is pipeline::Config, whose section structs are
# header-only: their include folders are used directly so that tests of the
# lower modules can generate sequences without building the whole estimator.
hylivo_library(sim
  SOURCES trajectory.cpp mesh.cpp texture.cpp raycaster.cpp camera_model.cpp illumination.cpp
          camera_sim.cpp lidar_sim.cpp degeneracy.cpp scenario.cpp scenarios_indoor.cpp
          scenarios_outdoor.cpp scenarios_corridor.cpp scenarios_lio.cpp world.cpp simulator.cpp
  PUBLIC_DEPS hylivo::common hylivo::config hylivo::io Eigen3::Eigen hylivo_deps::opencv
  PRIVATE_DEPS embree TBB::tbb fmt::fmt yaml-cpp)
foreach(module pipeline lio vio features hybrid glue)
  target_include_directories(hylivo_sim PUBLIC ${PROJECT_SOURCE_DIR}/src/${module}/include)
endforeach()

hylivo_test(sim_models
  SOURCES tests/test_sim_models.cpp
  DEPS hylivo::sim
  TIMEOUT 120)

hylivo_test(sim_sequence
  SOURCES tests/test_sim_sequence.cpp
  DEPS hylivo::sim nlohmann_json::nlohmann_json yaml-cpp
  TIMEOUT 240)

hylivo_test(sim_truth
  SOURCES tests/test_sim_truth.cpp
  DEPS hylivo::sim yaml-cpp
  TIMEOUT 240)

hylivo_benchmark(sim SOURCES bench/bench_sim.cpp DEPS hylivo::sim)

# The command end to end (the hylivo target is defined in apps/hylivo).
if(HYLIVO_BUILD_TESTS)
  add_test(NAME sim.cli_steady
    COMMAND hylivo sim --scenario steady --duration 2.5 --seed 2 --set camera.width=128 --set camera.height=96
            --set camera.cx=63.5 --set camera.cy=47.5 --set camera.fx=80 --set camera.fy=80
            --out ${CMAKE_CURRENT_BINARY_DIR}/sim_test_out/cli_steady)
  add_test(NAME sim.cli_bad_key
    COMMAND hylivo sim --scenario steady --set camera.exposure=1 --out ${CMAKE_CURRENT_BINARY_DIR}/sim_test_out/bad)
  set_tests_properties(sim.cli_bad_key PROPERTIES WILL_FAIL TRUE)
  set_tests_properties(sim.cli_steady sim.cli_bad_key PROPERTIES TIMEOUT 120 LABELS unit)
endif()
