hylivo_library(pipeline
  SOURCES config.cpp run_folder.cpp odometry.cpp frontends.cpp scan_register.cpp map_builder.cpp map_worker.cpp
  PUBLIC_DEPS hylivo::common hylivo::config hylivo::io hylivo::lio hylivo::vio hylivo::features hylivo::glue hylivo::hybrid nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb Threads::Threads)

hylivo_test(odometry SOURCES tests/test_odometry.cpp DEPS hylivo::pipeline hylivo::lio_testing TIMEOUT 120)
hylivo_test(light_switch SOURCES tests/test_light_switch.cpp DEPS hylivo::pipeline hylivo::sim hylivo::io
  LABELS e2e TIMEOUT 300)
hylivo_test(map SOURCES tests/test_map.cpp DEPS hylivo::pipeline nlohmann_json::nlohmann_json TIMEOUT 60)
# The map of a simulated run against the simulator's mesh and texture.
hylivo_test(map_sim SOURCES tests/test_map_sim.cpp DEPS hylivo::pipeline hylivo::sim hylivo::eval yaml-cpp TIMEOUT 240)
if(HYLIVO_BUILD_TESTS)
  add_test(NAME map.cli_no_map COMMAND hylivo map ${CMAKE_CURRENT_SOURCE_DIR}/tests --out ${CMAKE_CURRENT_BINARY_DIR}/x.ply)
  add_test(NAME map.cli_bad_format COMMAND hylivo map ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_map.cpp --out x.las)
  set_tests_properties(map.cli_no_map PROPERTIES PASS_REGULAR_EXPRESSION "hylivo map: error: .* holds no map")
  set_tests_properties(map.cli_bad_format PROPERTIES PASS_REGULAR_EXPRESSION "hylivo map: error: .*\\.ply or \\.pcd")
endif()
