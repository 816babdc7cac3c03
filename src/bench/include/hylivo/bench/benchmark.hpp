#pragma once
// One call for `hylivo bench` and `hylivo demo`: run a plan, then write the
// report of its run folders into OUT/report.
//
//   auto tables = hylivo::bench::run_and_report(hylivo::bench::demo_plan(), out_dir, options);
//   fmt::print("{}", tables.accuracy_markdown);
#include <filesystem>

#include <hylivo/bench/plan.hpp>
#include <hylivo/bench/report.hpp>
#include <hylivo/bench/runner.hpp>

namespace hylivo::bench {

struct BenchReport {
  BenchResult result;
  ReportTables tables;
  std::filesystem::path report_dir;
};

/// Runs `plan` into `out` (resumable) and writes the report into out/report.
BenchReport run_and_report(const Plan& plan, const std::filesystem::path& out, const RunnerOptions& runner = {},
                           const ReportOptions& report = {});

/// "default" → default_plan(), "demo" → demo_plan(), else a plan file.
Plan plan_from_argument(const std::string& plan);

}  // namespace hylivo::bench
