# The hylivo command. Each subcommand lives in its own cmd_*.cpp and registers
# itself (command.hpp); add the file and the module it needs below.
add_executable(hylivo main.cpp)
target_link_libraries(hylivo PRIVATE CLI11::CLI11 fmt::fmt hylivo::common)
hylivo_warnings(hylivo)
target_compile_definitions(hylivo PRIVATE HYLIVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Subcommands whose modules exist are compiled in.
set(HYLIVO_COMMANDS
  # file           : targets it needs
  "cmd_info.cpp:hylivo::io"
  "cmd_run.cpp:hylivo::pipeline"
  "cmd_models.cpp:hylivo::features"
  "cmd_match.cpp:hylivo::features"
  "cmd_sim.cpp:hylivo::sim"
  "cmd_eval.cpp:hylivo::eval"
  "cmd_bench.cpp:hylivo::bench"
  "cmd_report.cpp:hylivo::bench"
  "cmd_demo.cpp:hylivo::bench")
foreach(entry IN LISTS HYLIVO_COMMANDS)
  # Split at the first ':' only (target names contain '::').
  string(FIND "${entry}" ":" colon)
  string(SUBSTRING "${entry}" 0 ${colon} file)
  math(EXPR after "${colon} + 1")
  string(SUBSTRING "${entry}" ${after} -1 deps)
  string(REPLACE "," ";" deps "${deps}")
  set(ok TRUE)
  foreach(dep IN LISTS deps)
    if(NOT TARGET ${dep})
      set(ok FALSE)
    endif()
  endforeach()
  if(ok AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
    target_sources(hylivo PRIVATE ${file})
    target_link_libraries(hylivo PRIVATE ${deps})
  endif()
endforeach()

if(HYLIVO_BUILD_TESTS)
  add_test(NAME cli.help COMMAND hylivo --help)
  add_test(NAME cli.unknown_command COMMAND hylivo no-such-command)
  set_tests_properties(cli.unknown_command PROPERTIES WILL_FAIL TRUE)
endif()
