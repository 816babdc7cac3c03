hylivo_library(pipeline
  SOURCES config.cpp run_folder.cpp
  PUBLIC_DEPS hylivo::common hylivo::config hylivo::lio hylivo::vio hylivo::features hylivo::hybrid nlohmann_json::nlohmann_json)
