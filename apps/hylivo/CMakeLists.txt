# The hylivo command. Each subcommand lives in its own cmd_*.cpp and registers
# itself with the registry in command.hpp.
add_executable(hylivo
  main.cpp
  cmd_demo.cpp
  cmd_run.cpp
  cmd_info.cpp
  cmd_sim.cpp
  cmd_eval.cpp
  cmd_models.cpp
  cmd_match.cpp
  cmd_bench.cpp
  cmd_report.cpp
  cmd_map.cpp missing_models.cpp)
target_link_libraries(hylivo PRIVATE
  CLI11::CLI11 fmt::fmt
  hylivo::common hylivo::config hylivo::io hylivo::pipeline hylivo::sim hylivo::eval
  hylivo::features hylivo::glue hylivo::models hylivo::bench)
hylivo_warnings(hylivo)
# `hylivo ros`: the live node where Debian's ROS1 packages were found (src/ros).
if(TARGET hylivo::ros)
  target_sources(hylivo PRIVATE cmd_ros.cpp)
  target_link_libraries(hylivo PRIVATE hylivo::ros)
else()
  target_sources(hylivo PRIVATE cmd_ros_unavailable.cpp)
endif()
target_compile_definitions(hylivo PRIVATE HYLIVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(HYLIVO_BUILD_TESTS)
  add_test(NAME cli.help COMMAND hylivo --help)
  add_test(NAME cli.unknown_command COMMAND hylivo no-such-command)
  set_tests_properties(cli.unknown_command PROPERTIES WILL_FAIL TRUE)
endif()
