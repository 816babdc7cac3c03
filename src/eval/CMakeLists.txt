hylivo_library(eval
  SOURCES stats.cpp alignment.cpp association.cpp metrics.cpp json.cpp resource_sampler.cpp nvml.cpp
  PUBLIC_DEPS hylivo::common hylivo::io nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS fmt::fmt ${CMAKE_DL_LIBS})

hylivo_test(eval SOURCES tests/test_metrics.cpp tests/test_umeyama.cpp tests/test_resource_sampler.cpp
  DEPS hylivo::eval TIMEOUT 60)
