hylivo_library(features
  SOURCES
    dnn_model.cpp
    dnn_permute.cpp
    image_input.cpp
    kernels.cpp
    keypoint_ops.cpp
    matcher.cpp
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
    xfeat_net.cpp
  PUBLIC_DEPS hylivo::common hylivo_deps::opencv TBB::tbb
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

hylivo_test(features
  SOURCES
    tests/test_dnn_permute.cpp
    tests/test_mnn.cpp
    tests/test_models.cpp
    tests/test_orb.cpp
    tests/test_registry.cpp
    tests/test_safetensors.cpp
    tests/test_superpoint.cpp
    tests/test_xfeat.cpp
  DEPS hylivo::features TBB::tbb)

hylivo_benchmark(features SOURCES bench/bench_features.cpp DEPS hylivo::features TBB::tbb)

# Smoke tests of the CLI commands of this module (apps/hylivo/cmd_models.cpp, cmd_match.cpp).
if(HYLIVO_BUILD_TESTS)
  set(_images ${PROJECT_SOURCE_DIR}/testdata/images)
  add_test(NAME features.cli.models COMMAND hylivo models --no-checksum)
  set_tests_properties(features.cli.models PROPERTIES
    PASS_REGULAR_EXPRESSION "superpoint +(found|MISSING).*superpoint_lightglue +(found|MISSING)")
  foreach(pair orb_hd xfeat_mnn)
    add_test(NAME features.cli.match_${pair}
      COMMAND sh -c "$<TARGET_FILE:hylivo> match ${_images}/image1.png ${_images}/image2.png --pair ${pair} --out ${CMAKE_CURRENT_BINARY_DIR}/cli_match && test -s ${CMAKE_CURRENT_BINARY_DIR}/cli_match/matches_${pair}.png")
    set_tests_properties(features.cli.match_${pair} PROPERTIES
      PASS_REGULAR_EXPRESSION "matches [1-9][0-9]+: match")
  endforeach()
  add_test(NAME features.cli.match_unknown_pair
    COMMAND hylivo match ${_images}/image1.png ${_images}/image2.png --pair sift --out ${CMAKE_CURRENT_BINARY_DIR}/cli_match)
  set_tests_properties(features.cli.match_unknown_pair PROPERTIES PASS_REGULAR_EXPRESSION "unknown feature pair 'sift'")
  add_test(NAME features.cli.match_missing_image
    COMMAND hylivo match /nonexistent/a.png ${_images}/image2.png --out ${CMAKE_CURRENT_BINARY_DIR}/cli_match)
  set_tests_properties(features.cli.match_missing_image PROPERTIES PASS_REGULAR_EXPRESSION "does not exist")
endif()

# The reference checks again with each narrower kernel set (kernels.cpp picks the widest the CPU has;
# one the CPU lacks falls back to the next narrower).
if(HYLIVO_BUILD_TESTS)
  foreach(isa baseline avx2)
    add_test(NAME features.xfeat_reference_kernels_${isa}
      COMMAND test_features --gtest_filter=XFeatReference.DenseOutputsMatchOnnxRuntime:XFeatReference.EndToEnd*)
    set_tests_properties(features.xfeat_reference_kernels_${isa} PROPERTIES ENVIRONMENT HYLIVO_GLUE_KERNELS=${isa})
  endforeach()
endif()
