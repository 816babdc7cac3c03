#include <hylivo/bench/benchmark.hpp>

namespace hylivo::bench {

BenchReport run_and_report(const Plan& plan, const std::filesystem::path& out, const RunnerOptions& runner,
                           const ReportOptions& report) {
  BenchReport r;
  r.result = run_plan(plan, out, runner);
  r.report_dir = out / "report";
  ReportOptions options = report;
  if (options.title == ReportOptions{}.title) options.title = "hylivo benchmark: " + plan.name;
  r.tables = write_report(collect_runs({r.result.runs_dir}), r.report_dir, options);
  return r;
}

Plan plan_from_argument(const std::string& plan) {
  if (plan == "default") return default_plan();
  if (plan == "demo") return demo_plan();
  return load_plan(plan);
}

}  // namespace hylivo::bench
