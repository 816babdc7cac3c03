hylivo_header_library(hybrid DEPS hylivo::vio hylivo::features)
