hylivo_library(pipeline
  SOURCES config.cpp run_folder.cpp odometry.cpp frontends.cpp
  PUBLIC_DEPS hylivo::common hylivo::config hylivo::io hylivo::lio hylivo::vio hylivo::features hylivo::glue hylivo::hybrid nlohmann_json::nlohmann_json
  PRIVATE_DEPS TBB::tbb)

hylivo_test(odometry SOURCES tests/test_odometry.cpp DEPS hylivo::pipeline hylivo::lio_testing TIMEOUT 120)
hylivo_test(light_switch SOURCES tests/test_light_switch.cpp DEPS hylivo::pipeline hylivo::sim hylivo::io
  LABELS e2e TIMEOUT 300)
