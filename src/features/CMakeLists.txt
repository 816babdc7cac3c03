hylivo_library(features
  SOURCES
    image_input.cpp
    orb.cpp
    pairs.cpp
    registry.cpp
  PUBLIC_DEPS hylivo::common hylivo_deps::opencv)

hylivo_test(features
  SOURCES
    tests/test_orb.cpp
    tests/test_registry.cpp
  DEPS hylivo::features)
