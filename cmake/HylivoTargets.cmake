# Helpers that give every hylivo target the same shape:
#   hylivo_library(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
#       -> target hylivo_NAME, alias hylivo::NAME, public include dir ./include
#   hylivo_test(NAME SOURCES ... DEPS ... [LABELS ...] [TIMEOUT s])
#       -> GoogleTest executable registered with ctest
#   hylivo_benchmark(NAME SOURCES ... DEPS ...)
#       -> Google Benchmark executable (not part of the test suite)

function(hylivo_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wnon-virtual-dtor
    -Wno-deprecated-enum-enum-conversion)
  if(HYLIVO_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

function(hylivo_library name)
  cmake_parse_arguments(A "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(hylivo_${name} STATIC ${A_SOURCES})
  add_library(hylivo::${name} ALIAS hylivo_${name})
  target_include_directories(hylivo_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hylivo_${name} PUBLIC ${A_PUBLIC_DEPS} PRIVATE ${A_PRIVATE_DEPS})
  target_compile_definitions(hylivo_${name} PRIVATE HYLIVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(hylivo_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  hylivo_warnings(hylivo_${name})
endfunction()

function(hylivo_test name)
  if(NOT HYLIVO_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(A "" "TIMEOUT" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(test_${name} ${A_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${A_DEPS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_compile_definitions(test_${name} PRIVATE
    HYLIVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HYLIVO_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    HYLIVO_BINARY_DIR="${PROJECT_BINARY_DIR}")
  hylivo_warnings(test_${name})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  if(NOT A_LABELS)
    set(A_LABELS unit)
  endif()
  gtest_discover_tests(test_${name}
    TEST_PREFIX "${name}."
    DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    PROPERTIES TIMEOUT ${A_TIMEOUT} LABELS "${A_LABELS}")
endfunction()

function(hylivo_benchmark name)
  if(NOT HYLIVO_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(bench_${name} ${A_SOURCES})
  target_link_libraries(bench_${name} PRIVATE ${A_DEPS} benchmark::benchmark)
  target_compile_definitions(bench_${name} PRIVATE
    HYLIVO_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    HYLIVO_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  hylivo_warnings(bench_${name})
endfunction()

# A module that (so far) has headers only.
function(hylivo_header_library name)
  cmake_parse_arguments(A "" "" "DEPS" ${ARGN})
  add_library(hylivo_${name} INTERFACE)
  add_library(hylivo::${name} ALIAS hylivo_${name})
  target_include_directories(hylivo_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hylivo_${name} INTERFACE ${A_DEPS})
endfunction()
