hylivo_library(bench
  SOURCES plan.cpp subprocess.cpp runner.cpp csv_table.cpp run_record.cpp report_tables.cpp plot_data.cpp
          report_page.cpp report.cpp benchmark.cpp
  PUBLIC_DEPS hylivo::eval hylivo::io nlohmann_json::nlohmann_json
  PRIVATE_DEPS hylivo::config fmt::fmt yaml-cpp)

hylivo_test(bench SOURCES tests/test_plan.cpp tests/test_runner.cpp tests/test_report.cpp
  DEPS hylivo::bench TIMEOUT 120)
