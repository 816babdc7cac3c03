hylivo_header_library(lio DEPS hylivo::common)
