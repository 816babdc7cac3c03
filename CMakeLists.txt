cmake_minimum_required(VERSION 3.25)
project(hylivo VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HYLIVO_WERROR "Treat warnings as errors on hylivo's own targets" ON)
option(HYLIVO_BUILD_TESTS "Build the test suite" ON)
option(HYLIVO_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)

# ccache, where installed, makes rebuilds (a second checkout, a changed
# branch) mostly cache hits; nothing changes where it is absent.
find_program(HYLIVO_CCACHE ccache)
if(HYLIVO_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${HYLIVO_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${HYLIVO_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HylivoDependencies)
include(HylivoTargets)

if(HYLIVO_BUILD_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# Module order follows the dependency graph (each only uses those above it).
set(HYLIVO_MODULES common config io lio vio features glue models hybrid sim eval pipeline ros bench)
foreach(module IN LISTS HYLIVO_MODULES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()
add_subdirectory(apps/hylivo)
