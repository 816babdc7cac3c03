hylivo_library(features
  SOURCES
    dnn_model.cpp
    image_input.cpp
    keypoint_ops.cpp
    mnn.cpp
    models.cpp
    orb.cpp
    pairs.cpp
    registry.cpp
    safetensors.cpp
    sha256.cpp
    similarity.cpp
    superpoint.cpp
    xfeat.cpp
  PUBLIC_DEPS hylivo::common hylivo_deps::opencv
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

hylivo_test(features
  SOURCES
    tests/test_mnn.cpp
    tests/test_models.cpp
    tests/test_orb.cpp
    tests/test_registry.cpp
    tests/test_safetensors.cpp
    tests/test_superpoint.cpp
    tests/test_xfeat.cpp
  DEPS hylivo::features)
