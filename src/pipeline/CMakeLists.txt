hylivo_library(pipeline
  SOURCES config.cpp
  PUBLIC_DEPS hylivo::common hylivo::config hylivo::lio hylivo::vio hylivo::features hylivo::hybrid)
