hylivo_library(common
  SOURCES frame_stats.cpp
  PUBLIC_DEPS Eigen3::Eigen hylivo_deps::opencv fmt::fmt)

hylivo_test(common SOURCES tests/test_common.cpp DEPS hylivo::common)
