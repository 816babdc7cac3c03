hylivo_header_library(features DEPS hylivo::common)
