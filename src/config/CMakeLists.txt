hylivo_library(config
  SOURCES fields.cpp
  PUBLIC_DEPS hylivo::common yaml-cpp Eigen3::Eigen)

hylivo_test(config SOURCES tests/test_fields.cpp DEPS hylivo::config)
