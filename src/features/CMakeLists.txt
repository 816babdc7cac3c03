hylivo_library(features
  SOURCES
    image_input.cpp
    orb.cpp
    pairs.cpp
    registry.cpp
    safetensors.cpp
  PUBLIC_DEPS hylivo::common hylivo_deps::opencv
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

hylivo_test(features
  SOURCES
    tests/test_orb.cpp
    tests/test_registry.cpp
    tests/test_safetensors.cpp
  DEPS hylivo::features)
