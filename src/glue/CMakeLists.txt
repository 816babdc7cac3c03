hylivo_library(glue
  SOURCES
    lightglue.cpp
    lightglue_head.cpp
    lightglue_weights.cpp
    matchers.cpp
    mutual_filter.cpp
    nn.cpp
    random_weights.cpp
    register.cpp
    superglue.cpp
    superglue_weights.cpp
    tensor_map.cpp
    weights_file.cpp
  PUBLIC_DEPS hylivo::features Eigen3::Eigen TBB::tbb
  PRIVATE_DEPS fmt::fmt)

hylivo_test(glue
  SOURCES
    tests/test_config.cpp
    tests/test_converter.cpp
    tests/test_full_size.cpp
    tests/test_lighterglue.cpp
    tests/test_lightglue_random.cpp
    tests/test_matchers.cpp
    tests/test_superglue_random.cpp
  DEPS hylivo::glue hylivo::config)

hylivo_benchmark(glue
  SOURCES bench/bench_glue.cpp
  DEPS hylivo::glue)

# The reference checks again with each narrower kernel set (src/features/kernels.cpp).
if(HYLIVO_BUILD_TESTS)
  foreach(isa baseline avx2)
    add_test(NAME glue.lighterglue_reference_kernels_${isa}
      COMMAND test_glue --gtest_filter=LighterGlue.ReproducesOnnxRuntime:LightGlueRandom.FullPassMatchesReference)
    set_tests_properties(glue.lighterglue_reference_kernels_${isa} PROPERTIES ENVIRONMENT HYLIVO_GLUE_KERNELS=${isa})
  endforeach()
endif()
