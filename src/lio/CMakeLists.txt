hylivo_library(lio
  SOURCES iterated_update.cpp
  PUBLIC_DEPS hylivo::common Eigen3::Eigen)

hylivo_test(lio_manifold SOURCES tests/test_manifold.cpp tests/test_iterated_update.cpp DEPS hylivo::lio)
