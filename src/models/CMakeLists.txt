# Installing model weights into the user cache: download (libcurl), sha256,
# conversion of PyTorch checkpoints, validation, atomic install.
hylivo_library(models
  SOURCES
    convert.cpp
    download.cpp
    install.cpp
  PUBLIC_DEPS hylivo::features
  PRIVATE_DEPS hylivo::glue CURL::libcurl fmt::fmt)

# Downloads against an in-test HTTP server on 127.0.0.1; nothing reaches the network or ~/.cache.
hylivo_test(models
  SOURCES tests/test_install.cpp
  DEPS hylivo::models hylivo::glue nlohmann_json::nlohmann_json
  TIMEOUT 60)

# Smoke tests of `hylivo models fetch|import` (apps/hylivo/cmd_models.cpp), with a
# private XDG_CACHE_HOME; port 1 on the loopback address has no server.
if(HYLIVO_BUILD_TESTS)
  set(_cache ${CMAKE_CURRENT_BINARY_DIR}/cli_cache)
  add_test(NAME models.cli.fetch_unreachable
    COMMAND ${CMAKE_COMMAND} -E env XDG_CACHE_HOME=${_cache}
            $<TARGET_FILE:hylivo> models fetch superglue_outdoor --url http://127.0.0.1:1/superglue_outdoor.pth)
  set_tests_properties(models.cli.fetch_unreachable PROPERTIES PASS_REGULAR_EXPRESSION
    "hylivo models: error: superglue_outdoor: cannot reach http://127.0.0.1:1/superglue_outdoor.pth .*hylivo models import superglue_outdoor.pth --name superglue_outdoor")
  add_test(NAME models.cli.fetch_shipped
    COMMAND ${CMAKE_COMMAND} -E env XDG_CACHE_HOME=${_cache} $<TARGET_FILE:hylivo> models fetch xfeat lighterglue)
  set_tests_properties(models.cli.fetch_shipped PROPERTIES PASS_REGULAR_EXPRESSION
    "xfeat: ships with hylivo .*lighterglue: ships with hylivo")
  add_test(NAME models.cli.fetch_unknown
    COMMAND ${CMAKE_COMMAND} -E env XDG_CACHE_HOME=${_cache} $<TARGET_FILE:hylivo> models fetch sift)
  set_tests_properties(models.cli.fetch_unknown PROPERTIES PASS_REGULAR_EXPRESSION "unknown model 'sift'; known models")
  add_test(NAME models.cli.import_missing_file
    COMMAND ${CMAKE_COMMAND} -E env XDG_CACHE_HOME=${_cache}
            $<TARGET_FILE:hylivo> models import /nonexistent/superglue_outdoor.pth)
  set_tests_properties(models.cli.import_missing_file PROPERTIES PASS_REGULAR_EXPRESSION
    "'/nonexistent/superglue_outdoor.pth' does not exist")
  add_test(NAME models.cli.import_unknown_name
    COMMAND ${CMAKE_COMMAND} -E env XDG_CACHE_HOME=${_cache} $<TARGET_FILE:hylivo> models import ${PROJECT_SOURCE_DIR}/README.md)
  set_tests_properties(models.cli.import_unknown_name PROPERTIES PASS_REGULAR_EXPRESSION "say it with --name")
endif()
