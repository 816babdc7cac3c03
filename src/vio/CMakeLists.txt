hylivo_header_library(vio DEPS hylivo::lio)
