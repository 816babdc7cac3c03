hylivo_library(bench
  SOURCES plan.cpp subprocess.cpp runner.cpp csv_table.cpp run_record.cpp report_tables.cpp plot_data.cpp exposure_check.cpp drift_windows.cpp
          report_page.cpp report.cpp benchmark.cpp jobs.cpp snakemake.cpp
  PUBLIC_DEPS hylivo::eval hylivo::io nlohmann_json::nlohmann_json
  PRIVATE_DEPS hylivo::config fmt::fmt yaml-cpp)

hylivo_test(bench SOURCES tests/test_plan.cpp tests/test_runner.cpp tests/test_report.cpp tests/test_drift_windows.cpp
  tests/test_jobs.cpp
  DEPS hylivo::bench TIMEOUT 120)

if(HYLIVO_BUILD_TESTS)
  add_test(NAME bench.cli_report_no_runs COMMAND hylivo report ${CMAKE_CURRENT_SOURCE_DIR}/include)
  add_test(NAME bench.cli_bad_plan COMMAND hylivo bench --plan ${CMAKE_CURRENT_SOURCE_DIR}/no_such_plan.yaml
           --out ${CMAKE_CURRENT_BINARY_DIR}/bad_plan)
  set_tests_properties(bench.cli_report_no_runs PROPERTIES PASS_REGULAR_EXPRESSION "hylivo report: error: .*no run folders")
  set_tests_properties(bench.cli_bad_plan PROPERTIES PASS_REGULAR_EXPRESSION "hylivo bench: error: plan file .* not found")
  add_test(NAME bench.cli_unknown_job COMMAND hylivo bench --plan demo --out ${CMAKE_CURRENT_BINARY_DIR}/no_job
           --job simulate:steady)
  set_tests_properties(bench.cli_unknown_job PROPERTIES PASS_REGULAR_EXPRESSION
                       "hylivo bench: error: bench: unknown job 'simulate:steady' .*--list-jobs")
endif()

# The plan as a Snakemake workflow (workflow/Snakefile) against the built-in runner, the Slurm profile's
# dry-run, and the profile through Snakemake's Slurm executor with stand-in sbatch/sacct/srun; needs
# Debian's snakemake (deps/optional/snakemake.txt, installed by ./hylivo test).
if(HYLIVO_BUILD_TESTS)
  add_test(NAME bench.snakemake_workflow
    COMMAND python3 ${PROJECT_SOURCE_DIR}/workflow/tests/test_snakemake.py $<TARGET_FILE:hylivo> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/snakemake_workflow)
  add_test(NAME bench.snakemake_slurm_profile
    COMMAND python3 ${PROJECT_SOURCE_DIR}/workflow/tests/test_snakemake.py $<TARGET_FILE:hylivo> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/snakemake_slurm slurm)
  set_tests_properties(bench.snakemake_workflow bench.snakemake_slurm_profile PROPERTIES TIMEOUT 240 LABELS e2e)
endif()
