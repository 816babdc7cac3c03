hylivo_library(glue
  SOURCES
    kernels.cpp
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
