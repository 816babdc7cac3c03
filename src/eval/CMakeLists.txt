hylivo_library(eval
  SOURCES stats.cpp alignment.cpp association.cpp metrics.cpp json.cpp resource_sampler.cpp nvml.cpp exposure.cpp
  PUBLIC_DEPS hylivo::common hylivo::io nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS fmt::fmt ${CMAKE_DL_LIBS})

hylivo_test(eval SOURCES tests/test_metrics.cpp tests/test_umeyama.cpp tests/test_resource_sampler.cpp tests/test_exposure.cpp
  DEPS hylivo::eval TIMEOUT 60)

# CLI smoke tests on hand-computed data (tests/data/README.md).
if(HYLIVO_BUILD_TESTS)
  set(eval_data ${CMAKE_CURRENT_SOURCE_DIR}/tests/data)
  add_test(NAME eval.cli_ape_hand_computed
    COMMAND hylivo eval --gt ${eval_data}/ape_gt.tum --est ${eval_data}/ape_est.tum
            --json ${CMAKE_CURRENT_BINARY_DIR}/eval_cli.json)
  set_tests_properties(eval.cli_ape_hand_computed PROPERTIES
    PASS_REGULAR_EXPRESSION "m +0\\.1000 +0\\.1000 +0\\.1000 +0\\.0000 +0\\.1000 +0\\.1000 +80")
  add_test(NAME eval.cli_missing_file COMMAND hylivo eval --gt ${eval_data}/no_such.tum --est ${eval_data}/ape_est.tum)
  add_test(NAME eval.cli_bad_alignment
    COMMAND hylivo eval --gt ${eval_data}/ape_gt.tum --est ${eval_data}/ape_est.tum --align se4)
  add_test(NAME eval.cli_exposure_follows
    COMMAND hylivo eval --gt ${eval_data}/ape_gt.tum --est ${eval_data}/ape_est.tum
            --exposure ${eval_data}/exposure_sim.csv --frames ${eval_data}/exposure_frames.csv)
  set_tests_properties(eval.cli_exposure_follows PROPERTIES
    PASS_REGULAR_EXPRESSION "over 60 images.*levels \\(log\\) +1\\.000 +1\\.000.*changes over 1 s +1\\.000 +1\\.000")
  add_test(NAME eval.cli_exposure_without_estimate
    COMMAND hylivo eval --gt ${eval_data}/ape_gt.tum --est ${eval_data}/ape_est.tum
            --exposure ${eval_data}/exposure_sim.csv --frames ${eval_data}/exposure_frames_lio.csv)
  set_tests_properties(eval.cli_exposure_without_estimate PROPERTIES
    PASS_REGULAR_EXPRESSION "no inverse-exposure estimate in it")
  add_test(NAME eval.cli_windows
    COMMAND hylivo eval --gt ${eval_data}/ape_gt.tum --est ${eval_data}/ape_est.tum
            --frames ${eval_data}/exposure_frames.csv --windows 2)
  set_tests_properties(eval.cli_windows PROPERTIES
    PASS_REGULAR_EXPRESSION "Error gained per 2 s window.*0\\.0-2\\.0 +0\\.0 +100\\.0.*2\\.0-4\\.0 +200\\.0 +100\\.0 +\\* ")
  add_test(NAME eval.cli_frames_alone
    COMMAND hylivo eval --gt ${eval_data}/ape_gt.tum --est ${eval_data}/ape_est.tum
            --frames ${eval_data}/exposure_frames.csv)
  set_tests_properties(eval.cli_frames_alone PROPERTIES PASS_REGULAR_EXPRESSION "--frames goes with --exposure")
  set_tests_properties(eval.cli_missing_file PROPERTIES PASS_REGULAR_EXPRESSION "hylivo eval: error: .*not found")
  set_tests_properties(eval.cli_bad_alignment PROPERTIES PASS_REGULAR_EXPRESSION "unknown alignment 'se4'")
endif()
